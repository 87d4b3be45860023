"""Headless missions: a hand-checked tiny mission, purity, pairing, learners, mixed teams."""

from pathlib import Path

from hrl_search_core.building import Building, load_building, parse_building
from hrl_search_core.greedy_leader import GreedyLeader
from hrl_search_core.leader import LeaderModelTooLarge
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.learners import EpsilonSchedule, LearnerConfig, QLearner
from hrl_search_core.member_agent import MemberAgent
from hrl_search_core.mission.runner import Mission, MissionConfig, run_mission
from hrl_search_core.mission.sensor_model import CLASSES, SensorModel
from hrl_search_core.mission.team_policies import (
    GreedyMember, OverlayLearner, prepare, split_policy, Tables)
from hrl_search_core.vocabulary import Move
from hrl_search_core.world_model import DynamicsParams
import numpy as np
import pytest

BUILDINGS = Path(__file__).parent / 'buildings'
TINY = """
name: tiny
grid: |
  1.1 1.2
hazards: []
survivors: [[1, 2]]
robots:
  - {name: member_1, start: [1, 1]}
fire_spread_per_step: 0.0
"""


def perfect_sensor() -> SensorModel:
    """Every frame right, confidence 0.9."""
    return SensorModel({name: {'frames': 1, 'outcomes': [
        [2 if name.startswith('hazardous') else 1, int(name.endswith('survivor')), 0.9, 1]]}
        for name in CLASSES})


@pytest.fixture(scope='module')
def tiny() -> Building:
    return parse_building(TINY, 'tiny.yaml')


def test_tiny_mission_by_hand(tiny: Building) -> None:
    result = run_mission(tiny, 0, prepare('greedy', Tables(tiny, None)), perfect_sensor())
    # 0.0 s: first frame of 1.1, the robot waits for an order (Stay). 0.5 s: a second
    # frame (Stay), then the first heartbeat and the leader's initial order. 1.0 s: the
    # frame after the order; the greedy member goes for the unknown 1.2 (Right, 8 s).
    # 9.0 s: it arrives; its frame shows the survivor. Energy: three Stays and a move.
    assert result.events == [(0.5, 'order', 'member_1: partition 1 (rule-initial)'),
                             (9.0, 'found', '1.2 by member_1')]
    assert (result.exit_reason, result.time_to_all_s, result.survivors_found) == (
        'all survivors found', 9.0, 1)
    assert result.energy_used == pytest.approx(3 * 0.002 + 0.01)
    assert result.orders_by_source == {'rule-initial': 1} and result.robots_lost == 0


def test_tiny_mission_lost_to_fire(tiny: Building) -> None:
    config = MissionConfig(dynamics=DynamicsParams(destroy_probability=1.0))
    fire = parse_building(TINY.replace('hazards: []', 'hazards: [[1, 2]]'), 'fire.yaml')
    result = run_mission(fire, 0, prepare('greedy', Tables(fire, None)), perfect_sensor(),
                         config)
    # It arrives in burning 1.2 at 9.0 s; the world step of that tick destroys it.
    assert result.events[-1] == (9.0, 'destroyed', 'member_1')
    assert (result.exit_reason, result.survivors_found, result.robots_lost) == (
        'all robots lost', 0, 1)


def test_missions_are_pure_and_paired_by_seed() -> None:
    paper = load_building()
    tables = Tables(paper, None)
    sensor = SensorModel.load()
    config = MissionConfig(time_limit_s=120.0, dynamics=DynamicsParams(
        fire_spread_per_step=0.05))
    greedy, random = prepare('greedy', tables), prepare('random', tables)
    a, b = (run_mission(paper, 3, greedy, sensor, config) for _ in range(2))
    assert a.events == b.events and a.energy_used == b.energy_used
    other = run_mission(paper, 3, random, sensor, config)

    def fires(events: list[tuple[float, str, str]], until: float) -> list[object]:
        return [e for e in events if e[1] == 'fire' and e[0] <= until]

    until = min(a.sim_time_s, other.sim_time_s)
    assert fires(a.events, until) == fires(other.events, until), 'same seed, same fire'
    assert run_mission(paper, 4, greedy, sensor, config).events != a.events


@pytest.mark.parametrize('rule', ['eq7', 'eq8'])
def test_overlay_learner_updates_as_the_q_learner(rule: str) -> None:
    rng = np.random.default_rng(1)
    base = rng.random((6, 5))
    values = rng.random(6)
    config = LearnerConfig(alpha=0.3, gamma=0.9, rule=rule, epsilon=EpsilonSchedule(0, 0, 0))
    overlay = OverlayLearner(base, config, values)
    reference = QLearner(6, 5, config, q_init=base, values=values)
    for _ in range(50):
        s, a, s2 = int(rng.integers(6)), int(rng.integers(5)), int(rng.integers(6))
        r = float(rng.normal())
        assert overlay.update(s, a, r, s2) == pytest.approx(reference.update(s, a, r, s2))
    for s in range(6):
        assert np.allclose(overlay[s], reference.q[s])
    assert np.array_equal(base, np.random.default_rng(1).random((6, 5))), 'base untouched'


FOUR_WINGS = """
name: four-wings
grid: |
  1.1 1.2 2.1 2.2
  1.3 1.4 2.3 2.4
  3.1 3.2 4.1 4.2
  3.3 3.4 4.3 4.4
doors: [[[1, 2], [2, 1]], [[1, 3], [3, 1]], [[2, 4], [4, 2]], [[3, 4], [4, 3]]]
hazards: [[2, 3]]
survivors: [[1, 4], [4, 4], [3, 2]]
robots:
  - {name: r1, start: [1, 1]}
  - {name: r2, start: [2, 2]}
  - {name: r3, start: [3, 3]}
  - {name: r4, start: [4, 1]}
"""


def test_a_larger_team_runs_on_a_new_building() -> None:
    building = parse_building(FOUR_WINGS, 'four_wings.yaml')
    tables = Tables(building, None)
    sensor = SensorModel.load()
    config = MissionConfig(draw_truth=True)
    results = [run_mission(building, seed, prepare('greedy', tables), sensor, config)
               for seed in range(20)]
    assert sum(r.all_found for r in results) >= 15, 'the frontier team finds them mostly'
    assert all(r.survivors_total == 3 for r in results)
    found = {e[2].split()[0] for r in results for e in r.events if e[1] == 'found'}
    assert len(found) > 3, 'survivors drawn per seed, not the three of the file'


PAIR = """
name: pair
grid: |
  1.1 1.2 1.3
hazards: [[1, 3]]
survivors: [[1, 3]]
robots:
  - {name: member_1, start: [1, 1]}
  - {name: member_2, start: [1, 2]}
fire_spread_per_step: 0.0
"""


@pytest.mark.parametrize('name, shares', [('mdp', True), ('greedy', False)])
def test_members_hear_each_others_reports_at_the_next_frame(name: str, shares: bool) -> None:
    pair = parse_building(PAIR, 'pair.yaml')
    mission = Mission(pair, 0, prepare(name, Tables(pair, None)), perfect_sensor(),
                      MissionConfig())
    assert mission.advance() and mission.now_s == 1.0, 'the first decision'
    # 0.0 s: each member's frame of its start block; 0.5 s: each hears the other's.
    member_1, member_2 = mission.agents['member_1'], mission.agents['member_2']
    assert member_1.state.block_status == ((1, 1, 0) if shares else (1, 0, 0))
    assert member_2.state.block_status == ((1, 1, 0) if shares else (0, 1, 0))


@pytest.mark.parametrize('name, leader, member, shares', [
    ('mdp/greedy', LeaderPolicy, GreedyMember, False),
    ('greedy/mdp', GreedyLeader, MemberAgent, True)])
def test_a_mixed_team_takes_its_leader_from_one_policy_and_members_from_another(
        name: str, leader: type, member: type, shares: bool) -> None:
    pair = parse_building(PAIR, 'pair.yaml')
    tables = Tables(pair, None)
    mission = Mission(pair, 0, prepare(name, tables), perfect_sensor(), MissionConfig())
    assert type(mission.leader) is leader
    assert all(type(agent) is member and agent.shares_reports is shares
               for agent in mission.agents.values())
    # Run to the end: the parts work together, and a seed still fixes the mission.
    result = mission.run()
    again = run_mission(pair, 0, prepare(name, tables), perfect_sensor(), MissionConfig())
    assert result.survivors_found == 1 and result.events == again.events


def test_the_learning_members_explore_with_the_epsilon_given() -> None:
    pair = parse_building(PAIR, 'pair.yaml')
    tables = Tables(pair, None)
    robot, rng = pair.robots[0], np.random.default_rng(0)
    for epsilon in (0.0, 0.3):
        member = prepare('greedy/proposed', tables, member_epsilon=epsilon).make_member(robot, rng)
        assert member.learner is not None and member.learner.epsilon == epsilon
    planned = prepare('greedy/mdp', tables, member_epsilon=0.3).make_member(robot, rng)
    assert planned.learner is not None and planned.learner.epsilon == 0.0, (
        'the planned members do not explore')
    # Every move the table's, or every move a draw: other missions, each fixed by its seed.

    def events(epsilon: float) -> list[object]:
        policy = prepare('greedy/proposed', tables, member_epsilon=epsilon)
        return [run_mission(pair, seed, policy, perfect_sensor(), MissionConfig()).events
                for seed in range(3)]
    assert events(0.0) != events(1.0)
    assert events(0.0) == events(0.0)
    with pytest.raises(ValueError, match='member_epsilon'):
        prepare('proposed', tables, member_epsilon=1.5)


def test_the_learning_members_learn_at_the_rate_given() -> None:
    pair = parse_building(PAIR, 'pair.yaml')
    tables = Tables(pair, None)
    robot, rng = pair.robots[0], np.random.default_rng(0)
    for rate in (0.1, 0.5):
        member = prepare('greedy/proposed', tables, member_learning_rate=rate).make_member(
            robot, rng)
        assert isinstance(member.learner, OverlayLearner)
        assert member.learner.config.alpha == rate and member.learner.config.rule == 'eq8'
        s, s_next = member.index, member.index + 1
        before = member.learner[s][0]
        td = member.learner.update(s, 0, 100.0, s_next)
        assert member.learner[s][0] == pytest.approx(before + rate * td)
    for rate in (0.0, 1.5):
        with pytest.raises(ValueError, match='member_learning_rate'):
            prepare('proposed', tables, member_learning_rate=rate)


def test_each_part_of_a_mixed_team_reads_only_its_own_tables() -> None:
    # crowd.yaml: six robots, too many for the leader MDP even with robots alike; its
    # member model is small. The frontier leader reads no leader table, so it leads the
    # planned members; the planned leader is refused whoever its members are.
    crowd = load_building(BUILDINGS / 'crowd.yaml')
    tables = Tables(crowd, None)
    policy = prepare('greedy/mdp', tables)
    assert tables._leader is None, 'no leader model was built'
    result = run_mission(crowd, 0, policy, perfect_sensor(), MissionConfig(time_limit_s=60.0))
    assert result.orders_by_source and result.sim_time_s > 0.0
    for name in ('mdp/greedy', 'mdp'):
        with pytest.raises(LeaderModelTooLarge, match='crowd'):
            prepare(name, tables)
    # And the other way round: the frontier members read no member table.
    pair = Tables(parse_building(PAIR, 'pair.yaml'), None)
    prepare('mdp/greedy', pair)
    assert pair._member is None and pair._leader is not None


def test_a_team_policy_name_is_one_policy_or_a_leader_and_members() -> None:
    assert split_policy('proposed') == ('proposed', 'proposed')
    assert split_policy('proposed/greedy') == ('proposed', 'greedy')
    for bad in ('best', 'proposed/', 'proposed/best', 'mdp/greedy/random', ''):
        with pytest.raises(ValueError, match='LEADER/MEMBERS'):
            split_policy(bad)


def test_a_member_steps_only_when_a_step_is_due(tiny: Building) -> None:
    # A Stay of 1 s: the frame at 0.5 s is not a step, and nothing is sent for it; the
    # leader's order at 0.5 s ends the Stay, so the 1.0 s frame moves as before.
    policy = prepare('greedy', Tables(tiny, None), stay_period_s=1.0)
    result = run_mission(tiny, 0, policy, perfect_sensor())
    assert result.events == [(0.5, 'order', 'member_1: partition 1 (rule-initial)'),
                             (9.0, 'found', '1.2 by member_1')]
    assert result.energy_used == pytest.approx(2 * 0.002 + 0.01), 'two Stays, one move'


def test_a_destroyed_member_learns_it_and_a_kept_table_carries_it_to_the_next_mission(
        tiny: Building) -> None:
    fire = parse_building(TINY.replace('hazards: []', 'hazards: [[1, 2]]'), 'fire.yaml')
    config = MissionConfig(dynamics=DynamicsParams(destroy_probability=1.0),
                           time_limit_s=30.0, world_step_period_s=0.5)
    tables = Tables(fire, None)
    q, _ = tables.member()
    fresh, kept = (prepare('greedy/proposed', tables, keep_tables=keep) for keep in (False, True))
    assert not fresh.keeps_tables and kept.keeps_tables
    mission = Mission(fire, 0, kept, perfect_sensor(), config)
    agent = mission.agents['member_1']
    while agent.target is None:
        mission.advance()
    # 1.5 s (seen at the next decision): the first move (after the order's look at 1.0 s),
    # Right into the burning 1.2; it arrives at 9.5 s and the world step of that tick
    # destroys it, before any frame there: only destruction teaches that move its outcome
    # (the fault state's reward and value).
    assert (mission.now_s, agent.target) == (2.0, (1, 2))
    moved, right = agent.index, int(Move.RIGHT) - 1
    first = mission.run()
    assert first.events[-1] == (9.5, 'destroyed', 'member_1')
    assert agent.state.fault == 1 and isinstance(agent.learner, OverlayLearner)
    assert agent.learner[moved][right] < q[moved][right] - 100.0
    # A kept table starts the next mission where this one left it; after a death or two
    # the robot no longer takes that move first. A fresh table repeats the first mission.
    again = Mission(fire, 0, kept, perfect_sensor(), config)
    assert again.agents['member_1'].learner is agent.learner
    later = [again.run().events] + [run_mission(fire, 0, kept, perfect_sensor(), config).events
                                    for _ in range(2)]
    assert any(events != first.events for events in later)
    fresh_runs = [run_mission(fire, 0, fresh, perfect_sensor(), config).events
                  for _ in range(3)]
    assert fresh_runs == [first.events] * 3
    assert Mission(fire, 0, fresh, perfect_sensor(), config).agents[
        'member_1'].learner[moved][right] == q[moved][right]


TWINS = """
name: twins
grid: |
  1.1 1.2 1.3
hazards: []
survivors: [[1, 1], [1, 3]]
goals: 2
robots:
  - {name: member_1, start: [1, 2]}
  - {name: member_2, start: [1, 2]}
fire_spread_per_step: 0.0
"""


def test_two_members_in_one_block_claim_different_ways() -> None:
    # Both start in 1.2 with the same table, whose best first move is Left (ties go to the
    # lowest action). member_1's look claims 1.1 first (its name): member_2 goes Right.
    twins = parse_building(TWINS, 'twins.yaml')
    result = run_mission(twins, 0, prepare('mdp', Tables(twins, None)), perfect_sensor())
    assert result.events[-2:] == [(9.5, 'found', '1.1 by member_1'),
                                  (9.5, 'found', '1.3 by member_2')]
    # The frontier members share nothing: both drive into 1.1, and one goes on to 1.3.
    alone = run_mission(twins, 0, prepare('greedy', Tables(twins, None)), perfect_sensor())
    assert [event[2] for event in alone.events if event[1] == 'found'] == [
        '1.1 by member_1', '1.3 by member_1']
