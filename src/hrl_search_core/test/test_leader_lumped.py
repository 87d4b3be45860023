"""The lumped leader MDP (robots alike) is the full one, exactly, in fewer states."""

import itertools

from hrl_search_core.building import Building, load_building
from hrl_search_core.goal_belief import GoalBelief
from hrl_search_core.leader import LeaderMDP, LeaderParams, LeaderState, LumpedLeaderMDP
from hrl_search_core.leader.lumped import AgentOrbits, lumped_states
from hrl_search_core.leader_extension import team_leader_mdp, TeamLeaderMDP, TeamLeaderParams
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.policy_cache import leader_q, leader_solution
from hrl_search_core.solvers import value_iteration
from hrl_search_core.team import Team
from hrl_search_core.vocabulary import BlockStatus, Health
import numpy as np
import pytest

GAMMA = 0.9
MODELS = {
    'paper': lambda: LeaderMDP(3, 2, 2),
    # failed robots recover and standby ones fail: every flip of Fig. 2's A is possible
    'recovering': lambda: LeaderMDP(2, 3, 1, LeaderParams(p_recover=0.1, p_fail_standby=0.05)),
    'team': lambda: TeamLeaderMDP(3, 2, 2, TeamLeaderParams(
        goal_partition_priors=((0.7, 0.3), (0.2, 0.8)))),
}


@pytest.fixture(scope='module', params=sorted(MODELS))
def pair(request: pytest.FixtureRequest) -> tuple[LeaderMDP, LumpedLeaderMDP]:
    full = MODELS[request.param]()
    return full, LumpedLeaderMDP(full)


def test_multisets_are_numbered_one_to_one() -> None:
    orbits = AgentOrbits(3, 2)
    assert orbits.count == 120  # C(8 + 3 - 1, 3)
    every = np.array(list(itertools.combinations_with_replacement(range(8), 3))).T
    assert sorted(orbits.rank(every)) == list(range(120))
    assert (orbits.rank(orbits.types) == np.arange(120)).all()
    assert lumped_states(3, 2, 2) == 120 * 9 * 4


def test_every_renaming_of_the_agents_is_one_lumped_state(
        pair: tuple[LeaderMDP, LumpedLeaderMDP]) -> None:
    full, lumped = pair
    rows = lumped.rows_of(np.arange(full.n_states))
    assert set(rows.tolist()) == set(range(lumped.n_states))
    state = full.decode(int(np.random.default_rng(0).integers(full.n_states)))
    for order in itertools.permutations(range(full.n_agents)):
        def pick(group: tuple[int, ...]) -> tuple[int, ...]:
            return tuple(group[i] for i in order)

        renamed = LeaderState(pick(state.working), state.partition_status,
                              pick(state.assigned), state.goals, pick(state.standby))
        assert lumped.encode(renamed) == lumped.encode(state)


def test_rewards_values_and_q_rows_are_the_full_models(
        pair: tuple[LeaderMDP, LumpedLeaderMDP]) -> None:
    full, lumped = pair
    rows = lumped.rows_of(np.arange(full.n_states))
    assert np.array_equal(lumped.state_rewards()[rows], full.state_rewards())
    exact, merged = value_iteration(full, GAMMA, 1e-10), value_iteration(lumped, GAMMA, 1e-10)
    assert exact.q is not None and merged.q is not None
    assert np.abs(merged.values[rows] - exact.values).max() < 1e-7
    team_rows = np.stack([lumped.table_row(merged.q, full.decode(s))
                          for s in range(full.n_states)])
    assert np.abs(team_rows - exact.q).max() < 1e-7  # in the team's own agent numbering


def test_backups_agree_with_each_other(pair: tuple[LeaderMDP, LumpedLeaderMDP]) -> None:
    _, lumped = pair
    values = np.random.default_rng(1).random(lumped.n_states) * 100
    q = lumped.q_backup(values, GAMMA)
    best, actions = lumped.greedy_backup(values, GAMMA)
    assert np.array_equal(lumped.value_backup(values, GAMMA), q.max(axis=1))
    assert np.array_equal(best, q.max(axis=1))
    assert (q[np.arange(len(q)), actions] >= best - 1e-9 * np.abs(best)).all()


def test_sampled_steps_follow_the_full_models_transitions(
        pair: tuple[LeaderMDP, LumpedLeaderMDP]) -> None:
    full, lumped = pair
    rng = np.random.default_rng(2)
    checked = 0
    for s in rng.permutation(lumped.n_states):
        representative = lumped.decode(int(s))
        action = int(rng.integers(full.n_actions))
        exact: dict[int, float] = {}
        for nxt, prob in full.transition(representative, action):
            row = int(lumped.rows_of(np.array([full.encode(nxt)]))[0])
            exact[row] = exact.get(row, 0.0) + prob
        if len(exact) < 4:
            continue  # a state that can barely change says little
        n = 100_000
        drawn, rewards = lumped.sample_step(np.full(n, s), np.full(n, action), rng)
        assert np.array_equal(rewards, lumped.state_rewards()[drawn])
        seen = dict(zip(*np.unique(drawn, return_counts=True)))
        assert set(seen) <= set(exact)
        for row, prob in exact.items():  # within 5 standard errors
            assert abs(seen.get(row, 0) / n - prob) < 5 * np.sqrt(prob * (1 - prob) / n) + 1e-9
        checked += 1
        if checked == 3:
            break
    assert checked == 3


def test_planning_on_a_belief_reads_the_lumped_rows_alike() -> None:
    full = TeamLeaderMDP(3, 2, 2, TeamLeaderParams(goal_partition_priors=((0.5, 0.5),) * 2))
    lumped = LumpedLeaderMDP(full)
    exact, merged = value_iteration(full, GAMMA, 1e-10), value_iteration(lumped, GAMMA, 1e-10)
    w_full = full.state_rewards() + GAMMA * exact.values
    w_lumped = lumped.state_rewards() + GAMMA * merged.values
    mass = np.array([[0.9, 0.1], [0.3, 0.7]])
    for s in np.random.default_rng(3).integers(0, full.n_states, 20):
        state = full.decode(int(s))
        planned, _ = full.belief_q(state, mass, w_full)
        assert np.abs(lumped.belief_q(state, mass, w_lumped)[0] - planned).max() < 1e-7


def _heard(building: Building) -> Team:
    team = Team(building)
    for robot in building.robots:
        team.heartbeat(robot.name, 0.0, Health.OK, 1.0, robot.start)
    return team


def _lost_one(building: Building) -> Team:
    team = _heard(building)
    team.check_timeouts(5.0)  # every robot silent, then two heard again
    for robot in building.robots[1:]:
        team.heartbeat(robot.name, 5.0, Health.OK, 1.0, robot.start)
    return team


def _fire_and_a_find(building: Building) -> Team:
    team = _heard(building)
    team.block_report((1, 3), BlockStatus.HAZARDOUS, 0.9, False)
    team.block_report((2, 1), BlockStatus.FRIENDLY, 0.9, True)
    return team


def _partition_one_searched_empty(building: Building) -> Team:
    team = _heard(building)
    for block in building.blocks:
        if block[0] == 1:
            team.block_report(block, BlockStatus.FRIENDLY, 0.9, False)
    return team


def _crowded_in_partition_one(building: Building) -> Team:
    team = _heard(building)
    for robot in building.robots:
        team.assign(robot.name, 1)
    return team


def test_a_leader_on_the_lumped_table_gives_the_full_tables_orders() -> None:
    building = load_building()  # the paper's: 3 robots, 2 partitions, 2 goals
    full = team_leader_mdp(building)
    lumped = LumpedLeaderMDP(full)
    tables = [value_iteration(mdp, GAMMA, 1e-9).q for mdp in (full, lumped)]
    miss = SensorModel.load().survivor_miss_rate()
    given = 0
    for situation in (_heard, _lost_one, _fire_and_a_find, _partition_one_searched_empty,
                      _crowded_in_partition_one):
        for planned in (False, True):
            decisions = []
            for mdp, q in zip((full, lumped), tables):
                belief = GoalBelief(building, miss) if planned else None
                policy = LeaderPolicy(mdp, q, belief=belief, gamma=GAMMA)
                decisions.append(policy.decide(situation(building), 20.0))
            assert decisions[0] == decisions[1], (situation.__name__, planned)
            given += len(decisions[0][1])
    assert given > 0  # some situation asks for an order


def test_the_leaders_tables_share_one_solve_a_process() -> None:
    lumped = LumpedLeaderMDP(TeamLeaderMDP(2, 2, 1))
    solution = leader_solution(lumped)
    assert leader_solution(lumped) is solution  # the mdp table and both trainings
    assert np.array_equal(leader_q(lumped, 'mdp')[0], solution.q)
    assert leader_solution(LumpedLeaderMDP(TeamLeaderMDP(2, 2, 1))) is not solution
