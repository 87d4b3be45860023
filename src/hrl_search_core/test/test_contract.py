"""Both paper models meet the contract of ``mdp.py`` under the same names."""

from typing import Any

from hrl_search_core.building import load_building
from hrl_search_core.leader import ActionKind, LeaderMDP
from hrl_search_core.mdp import (GreedyBackup, MDPModel, SelfLoops, SparseTransitions,
                                 SplitValueBackup, ValueBackup)
from hrl_search_core.member import MemberMDP
from hrl_search_core.solvers import TabularMDP
import numpy as np
import pytest


@pytest.fixture(scope='module', params=['leader', 'member'])
def model(request: Any) -> MDPModel[Any]:
    if request.param == 'leader':
        return LeaderMDP(2, 2, 1)
    return MemberMDP(load_building())


def test_the_contract_names_agree(model: MDPModel[Any]) -> None:
    start = model.initial_state()
    index = model.encode(start)
    assert model.decode(index) == start
    assert model.n_states == int(np.prod(model.shape))
    assert model.state_reward(start) == model.state_rewards()[index]
    outcomes = model.transition(start, 0)
    assert sum(p for _, p in outcomes) == pytest.approx(1.0)
    assert model.action_name(0).startswith('1')
    q = model.q_backup(np.zeros(model.n_states), 0.9)
    assert q.shape == (model.n_states, model.n_actions)


def test_the_fast_paths_are_found_by_isinstance() -> None:
    leader, member = LeaderMDP(2, 2, 1), MemberMDP(load_building())
    for fast in (GreedyBackup, SplitValueBackup):
        assert isinstance(leader, fast) and isinstance(member, fast)
    assert isinstance(leader, ValueBackup) and isinstance(leader, SparseTransitions)
    assert not isinstance(member, ValueBackup) and not isinstance(member, SparseTransitions)
    tabular = TabularMDP(np.ones((1, 1, 1)), np.zeros((1, 1)))
    assert isinstance(tabular, SelfLoops) and not isinstance(tabular, GreedyBackup)


def test_the_leader_action_decoder_inverts_its_numbering() -> None:
    mdp = LeaderMDP(3, 2, 2)
    for i in range(3):
        for j in range(2):
            action = int(mdp.assign_actions[i, j])
            assert mdp.decode_action(action) == (ActionKind.ASSIGN, i, j)
        assert mdp.decode_action(int(mdp.standby_actions[i])) == (ActionKind.STANDBY, i, -1)
    assert mdp.decode_action(mdp.noop) == (ActionKind.NOOP, -1, -1)
    assert mdp.noop == mdp.n_actions - 1 == 3 * 2 + 3
    # Paper action 2 sends agent 1 to partition 2 (the class docstring's example).
    assert mdp.action_name(1) == '2: agent 1 -> partition 2'
    with pytest.raises(ValueError):
        mdp.decode_action(mdp.n_actions)
