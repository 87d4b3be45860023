"""
The leader's goal belief and the plan on it: a partition searched empty gives its mass away.

``GoalBelief`` (posterior partition masses from the reports), ``TeamLeaderMDP.belief_q``
(held to the kernel's backup of a model built with those masses as its priors) and the
policy that plans on it (``solo.yaml``: one robot, the survivor in the partition it does
not start in; before the belief, the planned leaders kept it in the partition it had
searched, in every mission). The search scale: a robot searches a block at a time, so the
mass it can find per step is its partition's mass per block (``line.yaml``: before the
scale, the planned leader took the small partition's only robot out of it).
"""

import dataclasses
from pathlib import Path

from hrl_search_core.building import load_building
from hrl_search_core.goal_belief import GoalBelief
from hrl_search_core.leader_extension import team_leader_mdp, TeamLeaderMDP
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.mission.runner import MissionConfig, run_mission
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.mission.team_policies import prepare, Tables
from hrl_search_core.policy_cache import leader_policy
from hrl_search_core.solvers import DEFAULT_GAMMA, value_iteration
from hrl_search_core.team import Team
from hrl_search_core.vocabulary import BlockStatus, Health
import numpy as np
import pytest

HERE = Path(__file__).parent / 'buildings'
SOLO = load_building(HERE / 'solo.yaml')
ELL = load_building(HERE / 'ell.yaml')
LINE = load_building(HERE / 'line.yaml')  # partitions of 6, 6 and 4 blocks, a uniform prior
MISS = 0.01


def heard(building) -> Team:  # type: ignore[no-untyped-def]
    team = Team(building)
    for robot in building.robots:
        team.heartbeat(robot.name, 0.0, Health.OK, 1.0, robot.start)
    return team


def test_with_no_report_the_belief_is_the_prior() -> None:
    belief = GoalBelief(ELL, MISS)
    prior = [[ELL.partition_prior(k, j) for j in (1, 2, 3)] for k in range(ELL.n_goals)]
    assert np.allclose(belief.partition_masses(heard(ELL)), prior)
    assert np.allclose(prior, [[4 / 12, 4 / 12, 4 / 12]] * 2)


def test_a_partition_searched_empty_gives_its_mass_to_the_others() -> None:
    team = heard(SOLO)
    belief = GoalBelief(SOLO, MISS)
    team.block_report((1, 1), BlockStatus.FRIENDLY, 0.9, False)
    one_block = belief.partition_masses(team)[0]
    assert one_block[0] == pytest.approx((0.25 * MISS + 0.25) / (0.25 * MISS + 0.75))
    team.block_report((1, 2), BlockStatus.FRIENDLY, 0.9, False)
    assert belief.partition_masses(team)[0] == pytest.approx(
        [2 * MISS / (2 * MISS + 2), 2 / (2 * MISS + 2)])
    # A frame below the leader's confidence is no look (Team ignores it).
    team.block_report((2, 1), BlockStatus.FRIENDLY, 0.2, False)
    assert belief.partition_masses(team)[0] == pytest.approx([MISS / (1 + MISS), 1 / (1 + MISS)])


def test_a_block_where_a_survivor_was_found_holds_no_other_goal() -> None:
    team = heard(ELL)
    belief = GoalBelief(ELL, MISS)
    team.block_report((3, 4), BlockStatus.FRIENDLY, 0.9, True)
    goal = team.goal_achieved.index(True)
    other = 1 - goal
    masses = belief.partition_masses(team)
    assert masses[other] == pytest.approx([4 / 11, 4 / 11, 3 / 11])
    assert masses[goal] == pytest.approx([1 / 3] * 3)  # an achieved goal keeps its prior


def test_every_block_searched_empty_leaves_the_priors_proportions() -> None:
    team = heard(ELL)
    for block in ELL.blocks:
        team.block_report(block, BlockStatus.FRIENDLY, 0.9, False)
    assert np.allclose(GoalBelief(ELL, MISS).partition_masses(team), [[1 / 3] * 3] * 2)


def test_the_model_scales_only_partitions_that_differ() -> None:
    line = team_leader_mdp(LINE)
    mean = 16 / 3
    assert line.params.search_scale == pytest.approx((mean / 6, mean / 6, mean / 4))
    # The prior's goal chances: alike in every partition, as the prior is uniform by block;
    # a whole goal in one partition is the paper's p_goal_likely there (the share capped).
    chances = line.goal_chances(line.goal_mass)
    assert np.allclose(chances, chances[0, 0])
    assert line.goal_chances(np.array([[0.0, 0.0, 1.0]]))[0, 2] == line.params.p_goal_likely
    # Partitions alike: no scale, the model (and its cached tables) as before.
    ell = team_leader_mdp(ELL)
    assert ell.params.search_scale == () and np.allclose(ell.search_scale, 1.0)
    assert np.allclose(ell.goal_chances(ell.goal_mass), ell.goal_mass * ell.params.p_goal_likely
                       + (1 - ell.goal_mass) * ell.params.p_goal_elsewhere)
    with pytest.raises(ValueError, match='search_scale'):
        dataclasses.replace(line.params, search_scale=(1.0, 0.0, 1.0))


def test_the_miss_rate_is_the_classifiers_measured_one() -> None:
    sensor = SensorModel.load()
    confident = sum(count for name in ('friendly_survivor', 'hazardous_survivor')
                    for _, _, confidence, count in sensor.table[name]['outcomes']
                    if confidence >= 0.5)
    missed = sum(count for name in ('friendly_survivor', 'hazardous_survivor')
                 for _, seen, confidence, count in sensor.table[name]['outcomes']
                 if confidence >= 0.5 and not seen)
    rate = sensor.survivor_miss_rate(0.5)
    assert rate == pytest.approx((missed + 1) / (confident + 2)) and 0.0 < rate < 0.05
    with pytest.raises(ValueError, match='miss_rate'):
        GoalBelief(SOLO, 1.0)


def solved(building):  # type: ignore[no-untyped-def]
    """Return the live model, its solved Q and V, and W = R + gamma V."""
    mdp = team_leader_mdp(building)
    solution = value_iteration(mdp, DEFAULT_GAMMA, 1e-6)
    assert solution.q is not None
    values = solution.q.max(axis=1)
    return mdp, solution.q, values, mdp.state_rewards() + DEFAULT_GAMMA * values


def with_priors(mdp, mass) -> TeamLeaderMDP:  # type: ignore[no-untyped-def]
    """Return the model with ``mass`` as its goal priors (what a belief plans on)."""
    return TeamLeaderMDP(mdp.n_agents, mdp.n_partitions, mdp.n_goals, dataclasses.replace(
        mdp.params, goal_partition_priors=tuple(tuple(row) for row in mass)))


def transition_stderr(mdp, state, stderr):  # type: ignore[no-untyped-def]
    """Return sqrt(sum T^2 se^2) per action from the reference transition (slow)."""
    return np.sqrt([sum(prob ** 2 * stderr[mdp.encode(nxt)] ** 2
                        for nxt, prob in mdp.transition(state, action))
                    for action in range(mdp.n_actions)])


@pytest.mark.parametrize('building', [load_building(), ELL, LINE], ids=['paper', 'ell', 'line'])
def test_the_plan_on_a_belief_is_the_models_backup_with_those_masses(building) -> None:
    mdp, q, values, next_values = solved(building)
    rng = np.random.default_rng(1)
    states = rng.integers(0, mdp.n_states, 60)
    # The prior's masses: the solved Q itself.
    for s in states[:20]:
        row, _ = mdp.belief_q(mdp.decode(int(s)), mdp.goal_mass, next_values)
        assert np.allclose(row, q[s], atol=1e-4)
    # Other masses: the kernel's backup of a model whose priors are those masses.
    mass = rng.dirichlet(np.ones(building.n_partitions), building.n_goals)
    other = with_priors(mdp, mass)
    backup = other.q_backup(values, DEFAULT_GAMMA).reshape(mdp.n_states, -1)
    for s in states:
        both = np.stack([next_values, next_values + 1], axis=1)
        rows, _ = mdp.belief_q(mdp.decode(int(s)), mass, both)
        assert rows.shape == (mdp.n_actions, 2)
        assert np.allclose(rows[:, 0], backup[s], atol=1e-9)
        assert np.allclose(rows[:, 1] - rows[:, 0], 1.0)  # a table's column each; T sums to 1


def test_one_states_basis_serves_every_belief() -> None:
    # The policy keeps a state's basis and reads it under each new belief: nothing in it
    # may depend on the masses.
    mdp, _, values, next_values = solved(LINE)
    rng = np.random.default_rng(3)
    stderr = rng.random(mdp.n_states)
    states = [mdp.decode(int(s)) for s in rng.integers(0, mdp.n_states, 10)]
    bases = [mdp.belief_basis(state, next_values, stderr) for state in states]
    for mass in [mdp.goal_mass] + [rng.dirichlet(np.ones(3), 2) for _ in range(2)]:
        other = with_priors(mdp, mass)
        backup = other.q_backup(values, DEFAULT_GAMMA).reshape(mdp.n_states, -1)
        for state, basis in zip(states, bases):
            row, se = mdp.belief_backup(basis, mass)
            assert np.allclose(row, backup[mdp.encode(state)], atol=1e-9)
        assert se is not None and np.allclose(  # the last state's (slow)
            se, transition_stderr(other, state, stderr))


def test_the_plans_standard_errors_carry_the_tables() -> None:
    mdp = team_leader_mdp(SOLO)
    rng = np.random.default_rng(2)
    stderr = rng.random(mdp.n_states)
    mass = np.array([[0.1, 0.9]])
    state = mdp.initial_state()
    _, se = mdp.belief_q(state, mass, np.zeros(mdp.n_states), stderr)
    assert se is not None
    assert se == pytest.approx(transition_stderr(with_priors(mdp, mass), state, stderr))


def searched_partition_one(policy: LeaderPolicy) -> tuple[Team, list]:  # type: ignore[type-arg]
    team = heard(SOLO)
    team.block_report((1, 1), BlockStatus.FRIENDLY, 0.9, False)
    team.block_report((1, 2), BlockStatus.FRIENDLY, 0.9, False)
    return team, policy.decide(team, 20.0)[1]


def test_the_policy_reads_a_new_belief_in_a_state_it_has_read(tmp_path) -> None:
    mdp = team_leader_mdp(SOLO)
    belief = GoalBelief(SOLO, MISS)
    policy, _ = leader_policy(mdp, 'q_learning', 10.0, cache_dir=tmp_path, belief=belief)
    assert policy._values is not None
    next_values, next_stderr, _ = policy._values
    team = heard(SOLO)
    team.block_report((1, 1), BlockStatus.FRIENDLY, 0.9, False)
    state = policy.state(team)
    first = policy.rows(team, state)
    # The next decision in the same state under the same masses reads the same rows,
    # kept and not written (no report came between).
    again = policy.rows(team, state)
    assert all(x is y for x, y in zip(first[:3], again[:3]))
    assert not first[0].flags.writeable
    team.block_report((1, 2), BlockStatus.FRIENDLY, 0.9, False)  # the masses, not the state
    assert policy.state(team) == state
    second = policy.rows(team, state)
    assert not np.allclose(first[0], second[0])
    for rows in (first, second):
        assert rows[3]  # on the belief
    q, se = mdp.belief_q(state, belief.partition_masses(team), next_values, next_stderr)
    assert np.allclose(second[0], q[:, 0]) and se is not None and np.allclose(second[1], se)


@pytest.mark.parametrize('kind', ['mdp', 'q_learning'])
def test_a_robot_that_searched_its_partition_empty_is_sent_on(kind: str, tmp_path) -> None:
    mdp = team_leader_mdp(SOLO)
    belief = GoalBelief(SOLO, SensorModel.load().survivor_miss_rate())
    policy, _ = leader_policy(mdp, kind, 10.0, cache_dir=tmp_path, belief=belief)
    team, [order] = searched_partition_one(policy)
    assert (order.robot, order.partition, order.standby) == ('member_1', 2, False)
    assert 'on the goal belief' in order.detail
    # Without the belief the same table keeps it where it searched (the miss mended).
    blind, _ = leader_policy(mdp, kind, 10.0, cache_dir=tmp_path)
    assert searched_partition_one(blind)[1] == []


def test_the_planned_teams_find_solos_survivor_in_every_seed(tmp_path) -> None:
    tables = Tables(SOLO, tmp_path)
    sensor = SensorModel.load()
    for name in ('mdp', 'proposed'):
        policy = prepare(name, tables)
        for seed in range(6):
            result = run_mission(SOLO, seed, policy, sensor, MissionConfig(time_limit_s=300.0))
            assert result.survivors_found == 1, (name, seed, result.exit_reason)


def test_the_small_partitions_only_robot_keeps_searching_it(tmp_path) -> None:
    # line.yaml at 10 s of seed 0: two blocks of each partition searched, all friendly;
    # partition 3 holds less mass than 2, but as much per unsearched block. Without the
    # search scale the solved leader sent member_3 from partition 3 to partition 2 here.
    mdp = team_leader_mdp(LINE)
    belief = GoalBelief(LINE, SensorModel.load().survivor_miss_rate())
    policy, _ = leader_policy(mdp, 'mdp', 10.0, cache_dir=tmp_path, belief=belief)
    team = heard(LINE)
    for block in [(1, 4), (1, 5), (2, 5), (2, 6), (3, 1), (3, 2)]:
        team.block_report(block, BlockStatus.FRIENDLY, 0.9, False)
    assert policy.decide(team, 10.0)[1] == []
    # Once partition 3 is searched through, its robot is sent where the goals may be.
    for block in [(3, 3), (3, 4)]:
        team.block_report(block, BlockStatus.FRIENDLY, 0.9, False)
    orders = policy.decide(team, 11.0)[1]
    assert [(o.robot, o.partition) for o in orders] in ([('member_3', 1)], [('member_3', 2)])


def test_the_planned_team_finds_both_survivors_of_the_line(tmp_path) -> None:
    tables = Tables(LINE, tmp_path)
    sensor = SensorModel.load()
    policy = prepare('mdp', tables)
    results = [run_mission(LINE, seed, policy, sensor, MissionConfig(time_limit_s=300.0))
               for seed in range(6)]
    assert all(r.all_found for r in results), [r.exit_reason for r in results]
    # The small partition's survivor (3.4) is found by the robot that starts there.
    assert all(('found', '3.4 by member_3') in {(e[1], e[2]) for e in r.events}
               for r in results), [r.events for r in results if not r.all_found]
