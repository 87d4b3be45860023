"""Tests of the member agent helper: folding observations and choosing moves."""

from hrl_search_core.building import load_building
from hrl_search_core.member import MemberMDP
from hrl_search_core.member import MemberState
from hrl_search_core.member_agent import MemberAgent
from hrl_search_core.member_agent import MemberObservation
from hrl_search_core.member_agent import preferred_action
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


def test_partition_becomes_explored_when_every_block_is_known(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 1))
    for move in (None, Move.RIGHT, Move.BACK, Move.LEFT, Move.BACK, Move.RIGHT, Move.BACK):
        if move is not None:
            agent.moved(move)
        agent.observe(MemberObservation(block_status=1))
    assert agent.state.paper_row() == '1 1 00 2 0 7 1111111 0'


def test_crossing_forgets_the_old_partition(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 7))
    agent.observe(MemberObservation(block_status=1))
    assert agent.moved(Move.RIGHT) == (2, 7)
    assert agent.state.block_status == (0,) * 7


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
    agent.moved(Move.BACK)
    assert agent.select_move(OneRow()) is Move.BACK
    agent.moved(Move.BACK)
    assert agent.select_move(OneRow()) is Move.RIGHT
    agent.moved(Move.RIGHT)
    assert agent.select_move(OneRow()) is Move.STRAIGHT, 'in the assigned partition: Q again'


def test_exploration_needs_and_uses_the_rng(mdp: MemberMDP) -> None:
    agent = MemberAgent(mdp, (1, 1))
    q = np.zeros((mdp.n_states, 5))
    with pytest.raises(ValueError, match='rng'):
        agent.select_move(q, epsilon=0.5)
    moves = [agent.select_move(q, 1.0, np.random.default_rng(5)) for _ in range(3)]
    again = [agent.select_move(q, 1.0, np.random.default_rng(5)) for _ in range(3)]
    assert moves == again
