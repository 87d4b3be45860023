"""Tests of value and policy iteration."""

from hrl_search_core.leader_mdp import LeaderMDP
from hrl_search_core.solvers import policy_iteration, TabularMDP, value_iteration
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


def test_value_iteration_cap():
    sol = value_iteration(two_state(), 0.9, tol=1e-12, max_iter=3)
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
    sol = value_iteration(mdp, 0.9, tol=1e-6, with_q=False)
    v = np.zeros(mdp.n_states)
    for _ in range(sol.sweeps):
        v, policy = mdp.greedy_backup(v, 0.9)
    np.testing.assert_array_equal(sol.values, v)
    np.testing.assert_array_equal(sol.policy, mdp.greedy_backup(v, 0.9)[1])


def test_bad_arguments():
    with pytest.raises(ValueError, match='gamma'):
        value_iteration(two_state(), 1.0)
    with pytest.raises(ValueError, match='probability'):
        TabularMDP(np.full((2, 1, 2), 0.7), np.zeros((2, 1)))
