"""Tests of the member agent: folding observations, choosing moves, the step, revisits."""

from dataclasses import replace
import math
from pathlib import Path

from hrl_search_core.building import load_building
from hrl_search_core.building import parse_building
from hrl_search_core.member import MemberMDP
from hrl_search_core.member import MemberState
from hrl_search_core.member_agent import Claim
from hrl_search_core.member_agent import Frame
from hrl_search_core.member_agent import MemberAgent
from hrl_search_core.member_agent import MemberObservation
from hrl_search_core.member_agent import preferred_action
from hrl_search_core.member_health import HealthConfig
from hrl_search_core.member_health import HealthMonitor
from hrl_search_core.vocabulary import BlockStatus
from hrl_search_core.vocabulary import Move
import numpy as np
import pytest


@pytest.fixture(scope='module')
def mdp() -> MemberMDP:
    return MemberMDP(load_building())


def test_observation_is_folded_into_the_state(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 6))
    index = agent.observe(MemberObservation(block_status=2, survivor_seen=True,
                                            energy_fraction=0.5, fault=False,
                                            companion_partitions=(2, 0, 1), assignment=0))
    # Survivor 2 of the paper building is in block 1.6: goal 2 is achieved.
    assert agent.state == MemberState.from_paper_row('0 1 01 1 1 6 0000020 0')
    assert index == mdp.encode(agent.state)
    agent.observe(MemberObservation(companion_partitions=(2,), energy_fraction=1.0,
                                    fault=True))
    assert (agent.state.companion, agent.state.energy, agent.state.fault) == (2, 2, 1)


def test_a_survivor_seen_again_achieves_no_second_goal(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 6))
    for _ in range(3):  # the look, the frames of a Stay, a later visit: the same survivor
        agent.observe(MemberObservation(block_status=1, survivor_seen=True))
    assert agent.state.goals == (0, 1) and agent.survivors_seen == {(1, 6)}
    agent.located((1, 5))
    agent.located((1, 6))
    agent.observe(MemberObservation(block_status=1, survivor_seen=True))
    assert agent.state.goals == (0, 1)
    agent.located((2, 7))
    agent.observe(MemberObservation(block_status=1, survivor_seen=True))
    assert agent.state.goals == (1, 1)  # another block: the other goal


def test_partition_becomes_explored_when_every_block_is_known(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 1))
    for move in (None, Move.RIGHT, Move.BACK, Move.LEFT, Move.BACK, Move.RIGHT, Move.BACK):
        if move is not None:
            agent.located(mdp.building.move(agent.position, move))
        agent.observe(MemberObservation(block_status=1))
    assert agent.state.paper_row() == '1 1 00 2 0 7 1111111 0'


def test_crossing_forgets_the_old_partition(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 7))
    agent.observe(MemberObservation(block_status=1))
    agent.team((2,))
    assert agent.state.companion == 2
    agent.located((2, 7))
    assert agent.position == (2, 7) and agent.state.block_status == (0,) * 7
    assert agent.state.companion == 2, 'cs is recomputed for the new partition'
    with pytest.raises(KeyError):
        agent.located((3, 1))


def test_greedy_move_prefers_stay_on_ties() -> None:
    assert preferred_action(np.array([1.0, 3.0, 3.0, 0.0, 2.0])) == 1
    assert preferred_action(np.array([3.0, 3.0, 3.0, 0.0, 3.0])) == 4


def test_select_move_follows_q_table_and_assignment(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 3))
    agent.observe(MemberObservation(block_status=1))

    class OneRow:

        def __getitem__(self, index: int) -> np.ndarray:
            assert index == agent.index
            return np.array([0.0, 0.0, 5.0, 1.0, 0.0])

    assert agent.select_move(OneRow()) is Move.STRAIGHT
    agent.observe(MemberObservation(assignment=2))
    # From 1.3 the shortest way into partition 2 is 1.5, 1.7, then the door.
    assert agent.select_move(OneRow()) is Move.BACK
    agent.located(mdp.building.move(agent.position, Move.BACK))
    assert agent.select_move(OneRow()) is Move.BACK
    agent.located(mdp.building.move(agent.position, Move.BACK))
    assert agent.select_move(OneRow()) is Move.RIGHT
    agent.located(mdp.building.move(agent.position, Move.RIGHT))
    assert agent.select_move(OneRow()) is Move.STRAIGHT, 'in the assigned partition: Q again'


def test_in_its_assigned_partition_a_member_does_not_drive_out(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 7))  # block 1.7: Right is the door to 2.7
    agent.observe(MemberObservation(block_status=1))

    class DoorFirst:

        def __getitem__(self, index: int) -> np.ndarray:
            return np.array([0.0, 9.0, 5.0, 0.0, 1.0])

    door_first = DoorFirst()
    assert agent.select_move(door_first) is Move.RIGHT  # no order: the table decides
    agent.observe(MemberObservation(assignment=1))
    assert agent.select_move(door_first) is Move.STRAIGHT
    rng = np.random.default_rng(0)
    moves = {agent.select_move(door_first, epsilon=1.0, rng=rng) for _ in range(200)}
    assert Move.RIGHT not in moves and Move.STRAIGHT in moves
    agent.observe(MemberObservation(assignment=2))
    assert agent.select_move(door_first) is Move.RIGHT  # the route to its partition


def test_exploration_needs_and_uses_the_rng(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 1))
    q = np.zeros((mdp.n_states, 5))
    with pytest.raises(ValueError, match='rng'):
        agent.select_move(q, epsilon=0.5)
    moves = [agent.select_move(q, 1.0, np.random.default_rng(5)) for _ in range(3)]
    again = [agent.select_move(q, 1.0, np.random.default_rng(5)) for _ in range(3)]
    assert moves == again


class _Recorder:
    """A learner whose table always prefers one action and that records its updates."""

    def __init__(self, action: int) -> None:
        self.row = np.zeros(5)
        self.row[action] = 1.0
        self.updates: list[tuple[int, int, float, int]] = []
        self.epsilon = 0.0

    @property
    def q(self) -> '_Recorder':
        return self

    def __getitem__(self, s: int) -> np.ndarray:
        return self.row

    def update(self, s: int, a: int, r: float, s_next: int, terminated: bool = False) -> float:
        self.updates.append((s, a, r, s_next))
        return 0.0


def _agent(mdp: MemberMDP, start: tuple[int, int], action: int,
           ttl: float = 60.0) -> tuple[MemberAgent, _Recorder]:
    learner = _Recorder(action)
    return MemberAgent(mdp, start, learner, HealthMonitor(HealthConfig()),
                       knowledge_ttl_s=ttl), learner


def _ordered(agent: MemberAgent, partition: int, now_s: float) -> None:
    """Give an order and answer the look it brings (the next frame is one)."""
    agent.order(partition, standby=False)
    look = agent.step(Frame(1, False, 0.9), now_s)
    assert (look.move, look.report) == (Move.STAY, True), 'a new order is looked at first'


def test_step_waits_for_an_order_then_moves_and_learns(mdp: MemberMDP) -> None:
    agent, learner = _agent(mdp, (1, 1), int(Move.RIGHT) - 1)
    agent.battery(1.0)
    assert agent.health is not None and math.isnan(agent.health.energy), 'health is fed apart'
    assert agent.energy == 1.0
    first = agent.step(Frame(1, False, 0.9), 0.0)
    assert (first.move, first.report, first.block) == (Move.STAY, True, (1, 1))
    assert agent.state.block_status[0] == 1 and learner.updates == []
    agent.order(1, standby=False)
    look = agent.step(Frame(1, False, 0.9), 0.5)
    assert (look.move, look.report) == (Move.STAY, True), 'a new order: first a look'
    assert look.claim == Claim((1, 2), underway=False), 'with the move it means to take'
    second = agent.step(Frame(1, False, 0.9), 1.0)
    assert second.move is Move.RIGHT and agent.target == (1, 2)
    assert second.claim == Claim((1, 2), underway=True)
    assert agent.position == (1, 1), 'the robot has not reported arriving yet'
    before = agent.index
    assert agent.located((1, 2)) and agent.target is None
    third = agent.step(Frame(2, False, 0.9), 9.0)
    assert third.block == (1, 2) and agent.state.block_status[:2] == (1, 2)
    s_next = mdp.encode(replace(agent.state, block=2))
    assert learner.updates == [(before, int(Move.RIGHT) - 1,
                                mdp.state_reward(replace(agent.state, block=2)), s_next)]


def test_step_ignores_frames_not_to_act_on(mdp: MemberMDP) -> None:
    agent, learner = _agent(mdp, (1, 1), 0)
    agent.order(1, standby=False)
    state = agent.state
    unsure = agent.step(Frame(2, True, 0.3), 0.0)
    assert (unsure.move, unsure.report) == (Move.STAY, False) and agent.state == state
    for t in range(5):
        agent.step(Frame(1, False, 0.9, quality=0.0), 0.5 * (t + 1))
    assert agent.health is not None and agent.health.faulty, '5 noise frames: a sensor fault'
    assert agent.step(Frame(1, False, 0.9), 3.0).move is Move.STAY, 'a faulty robot stays'


def test_friendly_knowledge_ages_and_the_partition_is_searched_again(mdp: MemberMDP) -> None:
    agent, _ = _agent(mdp, (1, 1), int(Move.STAY) - 1, ttl=60.0)
    agent.order(1, standby=False)
    for block, move in ((1, Move.RIGHT), (2, Move.BACK), (4, Move.LEFT), (3, Move.BACK),
                        (5, Move.RIGHT), (6, Move.BACK)):
        agent.step(Frame(2 if block == 3 else 1, False, 0.9), 10.0 * block)
        agent.located(mdp.building.move(agent.position, move))
    agent.step(Frame(1, False, 0.9), 70.0)
    assert agent.state.paper_row() == '1 1 00 2 0 7 1121111 0', 'all known: explored'
    agent.step(Frame(1, False, 0.9), 75.0)
    # Block 1.1 (seen at 10 s) is stale after 60 s; hazardous 1.3 does not age.
    assert agent.state.paper_row() == '0 1 00 2 0 7 0121111 0'
    agent.step(Frame(1, False, 0.9), 200.0)
    assert agent.state.paper_row() == '0 1 00 2 0 7 0020001 0', 'only fresh 1.7 and fire left'


def test_knowledge_ttl_is_checked(mdp: MemberMDP) -> None:
    with pytest.raises(ValueError, match='knowledge_ttl_s'):
        MemberAgent(mdp, (1, 1), knowledge_ttl_s=0.0)


def test_one_step_per_block_however_fast_frames_come(mdp: MemberMDP) -> None:
    agent, _ = _agent(mdp, (1, 1), int(Move.RIGHT) - 1)
    agent.order(1, standby=False)
    assert agent.due(-0.5)
    agent.step(Frame(1, False, 0.9), -0.5)  # the order's look
    assert agent.step(Frame(1, False, 0.9), 0.0).move is Move.RIGHT
    frames = [t / 30.0 for t in range(1, 30 * 29)]  # 29 s of a 30 Hz camera, no arrival
    assert not any(agent.due(t) for t in frames if t < 30.0)
    assert agent.due(30.0), 'a move not reported done in move_timeout_s is given up'
    agent.located((1, 1))
    assert not agent.due(1.0), 'a report of the block it left does not end the move'
    agent.located((1, 2))
    assert agent.due(1.0), 'the first frame after the arrival is a step'


def test_a_stay_lasts_its_period_and_news_ends_it(mdp: MemberMDP) -> None:
    agent, _ = _agent(mdp, (1, 1), int(Move.STAY) - 1)
    agent.order(1, standby=False)
    assert agent.step(Frame(1, False, 0.9), 0.0).move is Move.STAY
    assert agent.target is None and not agent.due(0.2) and agent.due(0.3)
    agent.team(())
    assert not agent.due(0.1), 'the same news is no news'
    agent.team((1,))
    assert agent.due(0.1), 'a companion entering the partition changes cs'
    agent.step(Frame(1, False, 0.9), 0.1)
    agent.order(2, standby=False)
    assert agent.due(0.2), 'a new order ends a Stay'
    with pytest.raises(ValueError, match='stay_period_s'):
        MemberAgent(mdp, (1, 1), stay_period_s=0.0)


def test_the_first_frame_in_a_new_block_is_a_look(mdp: MemberMDP) -> None:
    agent, learner = _agent(mdp, (1, 1), int(Move.BACK) - 1)
    _ordered(agent, 1, -0.5)
    assert agent.step(Frame(1, False, 0.9), 0.0).move is Move.BACK
    agent.located((1, 3))
    look = agent.step(Frame(1, False, 0.9), 8.0)
    assert (look.move, look.report, look.block) == (Move.STAY, True, (1, 3))
    assert len(learner.updates) == 1, 'the move that reached 1.3 is learned at the look'
    assert agent.step(Frame(1, False, 0.9), 8.5).move is Move.BACK, 'then it moves on'
    assert len(learner.updates) == 1, 'a look is no move: nothing more to learn'


def test_a_robot_on_standby_leaves_a_block_it_knows_to_burn(mdp: MemberMDP) -> None:
    agent, _ = _agent(mdp, (1, 3), int(Move.STAY) - 1)  # a table that would stay
    agent.order(1, standby=True)
    out = agent.step(Frame(2, False, 0.9), 0.0)
    assert out.move is not Move.STAY and agent.target not in (None, (1, 3))
    assert agent.target not in agent.hazards
    calm, _ = _agent(mdp, (1, 3), int(Move.RIGHT) - 1)
    calm.order(1, standby=True)
    assert calm.step(Frame(1, False, 0.9), 0.0).move is Move.STAY, 'out of fire it stays'
    faulty, _ = _agent(mdp, (1, 3), int(Move.RIGHT) - 1)
    for t in range(5):
        faulty.step(Frame(1, False, 0.9, quality=0.0), 0.5 * t)
    assert faulty.step(Frame(2, False, 0.9), 3.0).move is Move.STAY, 'a faulty robot stays'


def test_a_robot_that_arrives_in_fire_does_not_stop_to_look(mdp: MemberMDP) -> None:
    agent, learner = _agent(mdp, (1, 1), int(Move.BACK) - 1)
    _ordered(agent, 1, -0.5)
    agent.step(Frame(1, False, 0.9), 0.0)
    agent.located((1, 3))
    outcome = agent.step(Frame(2, False, 0.9), 8.0)
    assert (outcome.move, outcome.report) == (Move.BACK, True), 'reported, and out at once'
    assert (1, 3) in agent.hazards and len(learner.updates) == 1


def test_a_destroyed_robot_learns_the_fault_by_the_move_that_brought_it_there(
        mdp: MemberMDP) -> None:
    agent, learner = _agent(mdp, (1, 1), int(Move.BACK) - 1)
    _ordered(agent, 1, -0.5)
    agent.step(Frame(1, False, 0.9), 0.0)
    into = agent.index, int(Move.BACK) - 1
    agent.located((1, 3))
    assert agent.step(Frame(2, False, 0.9), 8.0).move is Move.BACK, 'leaving the fire'
    learned = len(learner.updates)
    assert agent.destroyed() is not None  # in 1.3, on the way out
    assert agent.state.fault == 1 and agent.state.block == 3
    assert learner.updates[learned:] == [
        (*into, mdp.state_reward(agent.state), agent.index)], 'the move in, not the move out'
    assert agent.destroyed() is None and len(learner.updates) == learned + 1, 'learned once'


def test_a_destroyed_robot_learns_the_fault_by_its_last_stay(mdp: MemberMDP) -> None:
    agent, learner = _agent(mdp, (1, 1), int(Move.STAY) - 1)
    agent.order(1, standby=False)
    agent.step(Frame(1, False, 0.9), 0.0)
    agent.step(Frame(1, False, 0.9), 0.5)
    stay = agent.index, int(Move.STAY) - 1
    agent.destroyed()
    assert learner.updates[-1] == (*stay, mdp.state_reward(agent.state), agent.index)
    assert mdp.state_reward(agent.state) < mdp.state_reward(replace(agent.state, fault=0))


def test_a_robot_destroyed_before_it_acts_learns_nothing(mdp: MemberMDP) -> None:
    agent, learner = _agent(mdp, (1, 3), int(Move.RIGHT) - 1)
    agent.step(Frame(2, False, 0.9), 0.0)  # waiting for its first order
    assert agent.destroyed() is None
    assert learner.updates == [] and agent.state.fault == 1


def test_a_companions_report_is_heard_before_moving_on(mdp: MemberMDP) -> None:
    # member_2's case of the paper building: at 1.4 it would go Left into 1.3, which
    # member_1 has just seen burning.
    agent, _ = _agent(mdp, (1, 2), int(Move.LEFT) - 1)
    agent.order(1, standby=False)
    agent.step(Frame(1, False, 0.9), 0.0)
    agent.located((1, 4))
    agent.step(Frame(1, False, 0.9), 8.0)
    agent.heard((1, 3), BlockStatus.HAZARDOUS, 8.0)
    assert agent.state.paper_row() == '0 1 00 2 0 4 0121000 0'
    assert agent.due(8.1), 'news that changes the state is a step at once'
    agent.heard((1, 5), BlockStatus.FRIENDLY, 8.0)
    agent.heard((1, 3), BlockStatus.FRIENDLY, 8.0)
    assert agent.state.paper_row() == '0 1 00 2 0 4 0121100 0', 'fire is not overwritten'
    agent.heard((2, 2), BlockStatus.HAZARDOUS, 8.0)
    assert agent.hazards == {(1, 3), (2, 2)}
    with pytest.raises(KeyError):
        agent.heard((3, 1), BlockStatus.HAZARDOUS, 8.0)


def _named(mdp: MemberMDP, name: str, start: tuple[int, int], move: Move) -> MemberAgent:
    return MemberAgent(mdp, start, _Recorder(int(move) - 1), HealthMonitor(HealthConfig()),
                       name=name)


def test_a_block_a_companion_drives_into_is_left_to_it(mdp: MemberMDP) -> None:
    agent = _named(mdp, 'member_2', (1, 1), Move.BACK)  # its table: Back, into 1.3
    _ordered(agent, 1, -0.5)
    agent.heard((1, 4), BlockStatus.FRIENDLY, -0.5, 'member_1', Claim((1, 3), underway=True))
    waits = agent.step(Frame(1, False, 0.9), 0.0)
    assert waits.move is Move.STAY and waits.claim is None, 'not after member_1 into 1.3'
    agent.heard((1, 3), BlockStatus.FRIENDLY, 8.0, 'member_1', None)  # there: no claim
    assert agent.step(Frame(1, False, 0.9), 8.5).move is Move.BACK, 'then 1.3 is free'


def test_a_claim_lapses_after_the_move_timeout_and_spares_known_blocks(
        mdp: MemberMDP) -> None:
    agent = _named(mdp, 'member_2', (1, 1), Move.BACK)
    _ordered(agent, 1, -0.5)
    agent.heard((1, 4), BlockStatus.FRIENDLY, 0.0, 'member_1', Claim((1, 3), underway=True))
    assert agent.step(Frame(1, False, 0.9), 0.5).move is Move.STAY
    assert agent.step(Frame(1, False, 0.9), 30.0).move is Move.STAY, 'still underway'
    assert agent.step(Frame(1, False, 0.9), 30.5).move is Move.BACK, 'a silent claimer'
    known = _named(mdp, 'member_2', (1, 1), Move.BACK)
    _ordered(known, 1, -0.5)
    known.heard((1, 3), BlockStatus.FRIENDLY, -0.5, 'member_3', None)
    known.heard((1, 4), BlockStatus.FRIENDLY, -0.5, 'member_1', Claim((1, 3), underway=True))
    assert known.step(Frame(1, False, 0.9), 0.0).move is Move.BACK, 'friendly: passing'


def test_claims_of_one_instant_go_to_the_first_name_and_a_move_underway_wins(
        mdp: MemberMDP) -> None:
    first = _named(mdp, 'member_1', (1, 1), Move.BACK)  # into 1.3
    second = _named(mdp, 'member_2', (1, 4), Move.LEFT)  # into 1.3 too
    first.order(1, standby=False)
    second.order(1, standby=False)
    looks = [agent.step(Frame(1, False, 0.9), 0.0) for agent in (first, second)]
    assert [look.claim for look in looks] == [Claim((1, 3), underway=False)] * 2
    first.heard((1, 4), BlockStatus.FRIENDLY, 0.0, 'member_2', looks[1].claim)
    second.heard((1, 1), BlockStatus.FRIENDLY, 0.0, 'member_1', looks[0].claim)
    assert first.step(Frame(1, False, 0.9), 0.5).move is Move.BACK
    assert second.step(Frame(1, False, 0.9), 0.5).move is Move.STAY
    # member_1 means to go into 1.3 when member_2, with no look, is already driving there.
    late = _named(mdp, 'member_1', (1, 1), Move.BACK)
    late.order(1, standby=False)
    late.step(Frame(1, False, 0.9), 0.0)
    late.heard((1, 4), BlockStatus.FRIENDLY, 0.0, 'member_2', Claim((1, 3), underway=True))
    assert late.step(Frame(1, False, 0.9), 0.5).move is Move.STAY


def test_the_route_to_an_assignment_goes_round_a_claimed_block_or_waits(
        mdp: MemberMDP) -> None:
    agent = _named(mdp, 'member_2', (1, 1), Move.STAY)
    agent.order(2, standby=False)
    assert agent.step(Frame(1, False, 0.9), 0.0).claim == Claim((1, 3), underway=False)
    agent.heard((1, 4), BlockStatus.FRIENDLY, 0.0, 'member_1', Claim((1, 3), underway=True))
    assert agent.step(Frame(1, False, 0.9), 0.5).move is Move.RIGHT, 'round by 1.2'
    hemmed = _named(mdp, 'member_2', (1, 1), Move.STAY)
    hemmed.order(2, standby=False)
    hemmed.step(Frame(1, False, 0.9), 0.0)
    hemmed.heard((1, 2), BlockStatus.HAZARDOUS, 0.0, 'member_3', None)
    hemmed.heard((1, 4), BlockStatus.FRIENDLY, 0.0, 'member_1', Claim((1, 3), underway=True))
    assert hemmed.step(Frame(1, False, 0.9), 0.5).move is Move.STAY, 'no way round: waits'
    hemmed.heard((1, 3), BlockStatus.FRIENDLY, 8.0, 'member_1', Claim((1, 5), underway=False))
    assert hemmed.step(Frame(1, False, 0.9), 8.5).move is Move.BACK


def test_a_robot_leaving_fire_takes_an_exit_no_companion_claimed(mdp: MemberMDP) -> None:
    agent = _named(mdp, 'member_2', (1, 3), Move.RIGHT)  # its table: Right, into 1.4
    _ordered(agent, 1, -0.5)
    agent.heard((1, 6), BlockStatus.FRIENDLY, -0.5, 'member_1', Claim((1, 4), underway=True))
    out = agent.step(Frame(2, False, 0.9), 0.0)
    assert out.move is not Move.STAY and agent.target not in (None, (1, 4), (1, 3))
    alone = _named(mdp, 'member_2', (1, 3), Move.RIGHT)
    _ordered(alone, 1, -0.5)
    alone.heard((1, 6), BlockStatus.FRIENDLY, -0.5, 'member_1', None)
    assert alone.step(Frame(2, False, 0.9), 0.0).move is Move.RIGHT


def test_fire_is_remembered_across_partitions_and_friendly_knowledge_is_not(
        mdp: MemberMDP) -> None:
    agent, _ = _agent(mdp, (1, 7), int(Move.STAY) - 1)
    agent.heard((2, 6), BlockStatus.HAZARDOUS, 0.0)
    agent.step(Frame(2, False, 0.9), 0.0)
    agent.located((2, 7))
    assert agent.state.paper_row() == '0 2 00 2 0 7 0000020 0', 'known fire of partition 2'
    agent.located((1, 7))
    assert agent.state.paper_row() == '0 1 00 2 0 7 0000002 0'


def test_paper_member_without_shared_reports(mdp: MemberMDP) -> None:
    learner = _Recorder(int(Move.BACK) - 1)
    agent = MemberAgent(mdp, (1, 1), learner, HealthMonitor(HealthConfig()),
                        shares_reports=False)
    agent.order(1, standby=False)
    agent.heard((1, 3), BlockStatus.HAZARDOUS, 0.0)
    assert agent.hazards == set() and agent.state.block_status == (0,) * 7
    agent.step(Frame(1, False, 0.9), 0.0)
    agent.located((1, 3))
    assert agent.step(Frame(2, False, 0.9), 8.0).move is Move.BACK, 'no look'
    assert agent.hazards == set()


def test_the_route_to_an_assignment_keeps_out_of_known_fire(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 1))
    agent.order(2, standby=False)
    # 1.1 -> 1.3 -> 1.5 -> 1.7 (Back from 1.5 reaches 1.7) -> 2.7 is the shortest route.
    assert agent.select_move(np.zeros((1, 5))) is Move.BACK
    agent.heard((1, 3), BlockStatus.HAZARDOUS, 0.0)
    assert agent.select_move(np.zeros((1, 5))) is Move.RIGHT, 'round by 1.2, 1.4, 1.6'
    agent.heard((1, 2), BlockStatus.HAZARDOUS, 0.0)
    assert agent.select_move(np.zeros((1, 5))) is Move.BACK, 'no way round: the shortest'
    assert agent.route_to(2) is Move.BACK


def test_exploration_never_enters_known_fire(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 1))
    agent.order(1, standby=False)
    rng = np.random.default_rng(3)
    assert {agent.select_move(np.zeros((1, 5)), 1.0, rng) for _ in range(200)} == set(Move)
    agent.heard((1, 3), BlockStatus.HAZARDOUS, 0.0)
    moves = {agent.select_move(np.zeros((1, 5)), 1.0, rng) for _ in range(200)}
    assert moves == set(Move) - {Move.BACK}, 'Back enters 1.3; a move into a wall stays'


@pytest.fixture(scope='module')
def comb() -> MemberMDP:
    # Two rows of six blocks, a partition each, doors 1.1-2.1 and 1.6-2.6 (test building).
    return MemberMDP(load_building(Path(__file__).parent / 'buildings' / 'comb.yaml'))


class _Prefers:
    """A Q-table whose every row prefers one move."""

    def __init__(self, move: Move) -> None:
        self.row = np.zeros(5)
        self.row[int(move) - 1] = 1.0

    def __getitem__(self, index: int) -> np.ndarray:
        return self.row


def _in_comb(comb: MemberMDP, block: tuple[int, int]) -> MemberAgent:
    agent = MemberAgent(comb, block)
    agent.order(block[0], standby=False)
    agent.observe(MemberObservation(block_status=1))
    return agent


def test_a_member_keeps_out_of_known_fire_while_a_way_round_exists(comb: MemberMDP) -> None:
    agent = _in_comb(comb, (2, 2))
    into_fire = _Prefers(Move.RIGHT)
    assert agent.select_move(into_fire) is Move.RIGHT, 'nothing known to burn yet'
    agent.heard((2, 3), BlockStatus.HAZARDOUS, 0.0)
    assert agent.allowed_moves() == [Move.LEFT, Move.STRAIGHT, Move.BACK, Move.STAY]
    assert agent.select_move(into_fire) is Move.STAY, '2.1 is still unsearched on this side'
    rng = np.random.default_rng(1)
    assert Move.RIGHT not in {agent.select_move(into_fire, 1.0, rng) for _ in range(100)}


def test_a_member_goes_round_fire_to_its_partitions_unsearched_blocks(
        comb: MemberMDP) -> None:
    agent = _in_comb(comb, (2, 2))
    agent.heard((2, 3), BlockStatus.HAZARDOUS, 0.0)
    agent.heard((2, 1), BlockStatus.FRIENDLY, 0.0)
    into_fire = _Prefers(Move.RIGHT)
    # 2.4-2.6 are beyond the fire; 2.6 is reached without it by 2.1, the corridor and 1.6.
    route = [Move.LEFT, Move.STRAIGHT] + [Move.RIGHT] * 5 + [Move.BACK]
    for move in route:
        assert agent.select_move(into_fire) is move, agent.position
        agent.located(comb.building.move(agent.position, move))
    assert agent.position == (2, 6)
    assert agent.select_move(_Prefers(Move.LEFT)) is Move.LEFT, 'arrived: the table decides'


def test_with_no_way_round_a_member_may_cross_known_fire(comb: MemberMDP) -> None:
    agent = _in_comb(comb, (2, 2))
    agent.heard((2, 3), BlockStatus.HAZARDOUS, 0.0)
    agent.heard((2, 1), BlockStatus.FRIENDLY, 0.0)
    agent.heard((1, 6), BlockStatus.HAZARDOUS, 0.0)  # the corridor's far end burns too
    assert agent.select_move(_Prefers(Move.RIGHT)) is Move.RIGHT
    rng = np.random.default_rng(2)
    assert Move.RIGHT not in {agent.select_move(_Prefers(Move.STAY), 1.0, rng)
                              for _ in range(100)}, 'an exploring draw never enters fire'


def test_a_member_in_fire_leaves_by_a_door_out_of_its_partition(comb: MemberMDP) -> None:
    agent = _in_comb(comb, (2, 1))
    agent.heard((2, 1), BlockStatus.HAZARDOUS, 0.0)
    assert agent.allowed_moves() == [Move.RIGHT], 'out of the fire, in the partition'
    agent.heard((2, 2), BlockStatus.HAZARDOUS, 0.0)
    assert agent.allowed_moves() == [Move.STRAIGHT], 'the door is the only way out'
    assert agent.select_move(_Prefers(Move.STAY)) is Move.STRAIGHT
    paper = MemberAgent(comb, (2, 1), shares_reports=False)
    paper.order(2, standby=False)
    assert Move.STRAIGHT not in paper.allowed_moves(), "the paper's member keeps the door rule"


def test_a_smaller_partition_is_searched_with_its_padding_known() -> None:
    # Partitions of three and two blocks: Bc keeps three digits, partition 2's third is
    # padding, friendly from the entry and never aged, so two known blocks explore it.
    small = MemberMDP(parse_building("""\
name: unequal
grid: |
  1.1 1.2 1.3 2.1 2.2
doors: [[[1, 3], [2, 1]]]
goals: 1
robots:
  - {name: m, start: [1, 3]}
"""))
    agent = MemberAgent(small, (1, 3), knowledge_ttl_s=60.0, shares_reports=True)
    agent.heard((2, 2), BlockStatus.HAZARDOUS, 0.0)
    agent.located((2, 1))
    assert agent.state.block_status == (0, 2, 1) and agent.state.partition_explored == 0
    agent.observe(MemberObservation(block_status=1))
    assert agent.state.block_status == (1, 2, 1) and agent.state.partition_explored == 1
    agent.forget_stale(1000.0)  # nothing was seen at a known time: nothing ages
    assert agent.state.block_status == (1, 2, 1)
    agent.located((1, 3))
    assert agent.state.block_status == (0, 0, 0), 'partition 1 has three blocks of its own'
