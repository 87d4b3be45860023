"""Tests of value and policy iteration."""

from hrl_search_core.leader import LeaderMDP
from hrl_search_core.solvers import (policy_iteration, split_backup, TabularMDP,
                                     value_iteration)
import numpy as np
import pytest


def two_state() -> TabularMDP:
    # State 0: action 0 stays (reward 1), action 1 goes to 1 (reward 0).
    # State 1: both actions stay, reward 2. V(1) = 2 / (1 - g); V(0) = max(1/(1-g), g V(1)).
    p = np.zeros((2, 2, 2))
    p[0, 0, 0] = p[0, 1, 1] = p[1, 0, 1] = p[1, 1, 1] = 1.0
    r = np.array([[1.0, 0.0], [2.0, 2.0]])
    return TabularMDP(p, r)


def test_value_iteration_closed_form():
    gamma = 0.9
    sol = value_iteration(two_state(), gamma, tol=1e-10)
    v1 = 2.0 / (1.0 - gamma)
    np.testing.assert_allclose(sol.values, [gamma * v1, v1], atol=1e-8)
    assert sol.policy[0] == 1 and sol.converged


def test_split_backup_by_hand():
    # Both states have a self-loop of probability 1 under action 0 (and state 1 under 1),
    # so their Jacobi values are R / (1 - g) from any V; action 1 of state 0 has none.
    mdp, gamma = two_state(), 0.9
    loops = mdp.self_loop_probabilities()
    np.testing.assert_array_equal(loops, [[1.0, 0.0], [1.0, 1.0]])
    v = np.zeros(2)
    np.testing.assert_allclose(split_backup(mdp.q_backup(v, gamma), v, loops, gamma),
                               [1.0 / 0.1, 2.0 / 0.1])
    v = np.array([10.0, 20.0])
    # State 0: Q = (1 + 9, 0.9 * 20) = (10, 18); J(0, 0) = (10 - 9) / 0.1 = 10.
    np.testing.assert_allclose(split_backup(mdp.q_backup(v, gamma), v, loops, gamma),
                               [18.0, 20.0])


def test_split_value_iteration_closed_form_in_three_sweeps():
    gamma = 0.9
    split = value_iteration(two_state(), gamma, tol=1e-10)
    plain = value_iteration(two_state(), gamma, tol=1e-10, split_self_loops=False)
    np.testing.assert_allclose(split.values, [18.0, 20.0], rtol=1e-14)
    assert split.split_self_loops and split.sweeps == 3 and split.converged
    assert not plain.split_self_loops and plain.sweeps > 200
    np.testing.assert_array_equal(split.policy, plain.policy)


class _PlainOnly:
    """A model with a backup and nothing else (no self-loop probabilities)."""

    def __init__(self, model: TabularMDP) -> None:
        self.model = model
        self.n_states, self.n_actions = model.n_states, model.n_actions

    def q_backup(self, values: np.ndarray, gamma: float) -> np.ndarray:
        return self.model.q_backup(values, gamma)


def test_value_iteration_sweeps_plainly_without_self_loops():
    sol = value_iteration(_PlainOnly(two_state()), 0.9, tol=1e-10)  # type: ignore[arg-type]
    assert not sol.split_self_loops and sol.sweeps > 200 and sol.converged
    np.testing.assert_allclose(sol.values, [18.0, 20.0], atol=1e-8)


def test_value_iteration_cap():
    sol = value_iteration(two_state(), 0.9, tol=1e-12, max_iter=3, split_self_loops=False)
    assert sol.sweeps == 3 and not sol.converged


def test_policy_iteration_agrees_with_value_iteration():
    gamma = 0.5
    sol = policy_iteration(two_state(), gamma, tol=1e-10)
    np.testing.assert_allclose(sol.values, [gamma * 4.0 if gamma * 4.0 > 2.0 else 2.0, 4.0],
                               atol=1e-8)
    assert sol.converged


def test_leader_vi_and_pi_same_values():
    mdp = LeaderMDP(2, 2, 1)
    vi = value_iteration(mdp, 0.9, tol=1e-9)
    pi = policy_iteration(mdp, 0.9, tol=1e-9)
    np.testing.assert_allclose(vi.values, pi.values, atol=1e-6)
    # Both policies are greedy: their actions have the optimal Q.
    q = vi.q
    assert q is not None
    rows = np.arange(mdp.n_states)
    np.testing.assert_allclose(q[rows, pi.policy], q.max(axis=1), atol=1e-6)


def test_leader_value_sweeps_match_greedy_sweeps():
    # The value-only sweeps (value_backup) give the iterates of greedy_backup bit for bit.
    mdp = LeaderMDP(2, 2, 1)
    sol = value_iteration(mdp, 0.9, tol=1e-6, with_q=False, split_self_loops=False)
    v = np.zeros(mdp.n_states)
    for _ in range(sol.sweeps):
        v, policy = mdp.greedy_backup(v, 0.9)
    np.testing.assert_array_equal(sol.values, v)
    np.testing.assert_array_equal(sol.policy, mdp.greedy_backup(v, 0.9)[1])


def test_leader_split_sweeps_reach_the_plain_solution_sooner():
    # The paper's size: the same greedy policy, values within the stopping bound.
    mdp, gamma, tol = LeaderMDP(3, 2, 2), 0.9, 1e-6
    split = value_iteration(mdp, gamma, tol=tol, with_q=False)
    plain = value_iteration(mdp, gamma, tol=tol, with_q=False, split_self_loops=False)
    assert split.split_self_loops and split.converged and plain.converged
    assert split.sweeps < plain.sweeps / 4
    bound = 2.0 * gamma / (1.0 - gamma) * tol
    assert np.abs(split.values - plain.values).max() < bound
    np.testing.assert_array_equal(split.policy, plain.policy)


def test_bad_arguments():
    with pytest.raises(ValueError, match='gamma'):
        value_iteration(two_state(), 1.0)
    with pytest.raises(ValueError, match='probability'):
        TabularMDP(np.full((2, 1, 2), 0.7), np.zeros((2, 1)))
