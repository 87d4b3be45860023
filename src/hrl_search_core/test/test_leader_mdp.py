"""Tests of the leader MDP: encoding, reward (3), the factored transitions of Fig. 2."""

import math

from hrl_search_core.leader import LeaderMDP, LeaderParams, LeaderState
from hrl_search_core.mdp import greedy_actions
from hrl_search_core.solvers import split_backup, value_iteration
import numpy as np
import pytest


@pytest.fixture(scope='module')
def small() -> LeaderMDP:
    return LeaderMDP(2, 2, 1, LeaderParams(p_recover=0.1, p_fail_standby=0.03))


def test_sizes_match_paper():
    mdp = LeaderMDP(3, 2, 2)
    assert (mdp.n_states, mdp.n_actions) == (18432, 10)
    assert LeaderMDP(4, 3, 3).n_states == 4_478_976


def test_encode_decode_round_trip(small):
    for index in range(small.n_states):
        assert small.encode(small.decode(index)) == index


def test_action_numbering_as_paper():
    mdp = LeaderMDP(3, 2, 2)
    assert mdp.action_name(1) == '2: agent 1 -> partition 2'
    assert mdp.action_name(6) == '7: agent 1 standby'
    assert mdp.action_name(9) == '10: NOOP'


def test_reward_by_hand():
    prm = LeaderParams(lambda_goals=1.0, lambda_working=2.0, lambda_standby=3.0,
                       lambda_spread=4.0, lambda_hostile=5.0, lambda_unexplored=6.0)
    mdp = LeaderMDP(3, 2, 2, prm)
    # goals 1, working 3, working on standby 1 (agent 1), partitions with <= 2 agents: 1
    # (partition 1 holds all three), hostile partitions with > 1 agent: 1, unknown: 1.
    state = LeaderState.from_strings('111', '20', '111', '10', '011')
    expected = (1 * math.e ** 1 + 2 * math.e ** 3 - 3 * math.e ** 1 + 4 * math.e ** 1
                - 5 * math.e ** 1 - 6 * math.e ** 1)
    assert mdp.state_reward(state) == pytest.approx(expected)
    # A failed agent on standby is not penalised (reading of the standby term).
    failed = LeaderState.from_strings('011', '20', '111', '10', '011')
    assert mdp.state_reward(failed) == pytest.approx(
        math.e + 2 * math.e ** 2 - 3 + 4 * math.e - 5 * math.e - 6 * math.e)


def test_transition_rows_sum_to_one_and_match_backup(small):
    rng = np.random.default_rng(0)
    values = rng.normal(size=small.n_states)
    q = small.q_backup(values, 0.9)
    target = small.state_rewards() + 0.9 * values
    for action in range(small.n_actions):
        src, dst, prob = small.transition_entries(action)
        rows = np.bincount(src, weights=prob, minlength=small.n_states)
        np.testing.assert_allclose(rows, 1.0)
        expected = np.bincount(src, weights=prob * target[dst], minlength=small.n_states)
        np.testing.assert_allclose(q[:, action], expected)


def test_one_row_by_hand():
    prm = LeaderParams(p_discover=0.5, p_friendly=0.25, p_fail_unknown=0.1,
                       p_fail_friendly=0.0, p_fail_hostile=0.4)
    mdp = LeaderMDP(1, 1, 0, prm)
    start = mdp.encode(LeaderState((1,), (0,), (1,), (), (1,)))
    src, dst, prob = mdp.transition_entries(mdp.noop, np.array([start]))
    got = {str(mdp.decode(int(d))): float(p) for d, p in zip(dst, prob)}
    assert got == pytest.approx({
        'A=1 B=0 C=1 G= Sb=1': 0.5 * 0.9, 'A=0 B=0 C=1 G= Sb=1': 0.5 * 0.1,
        'A=1 B=1 C=1 G= Sb=1': 0.125, 'A=1 B=2 C=1 G= Sb=1': 0.375 * 0.6,
        'A=0 B=2 C=1 G= Sb=1': 0.375 * 0.4})


def test_unknown_partition_stays_unknown_without_agents():
    mdp = LeaderMDP(2, 2, 1)
    state = mdp.encode(LeaderState((1, 1), (0, 0), (1, 1), (0,), (1, 1)))
    _, dst, _ = mdp.transition_entries(mdp.noop, np.array([state]))
    assert all(mdp.decode(int(d)).partition_status[1] == 0 for d in dst)


def test_sample_step_matches_transition_entries(small):
    rng = np.random.default_rng(3)
    n = 200_000
    state, action = 37, 1
    nxt, rewards = small.sample_step(np.full(n, state), np.full(n, action), rng)
    src, dst, prob = small.transition_entries(action, np.array([state]))
    exact = np.zeros(small.n_states)
    np.add.at(exact, dst, prob)
    empirical = np.bincount(nxt, minlength=small.n_states) / n
    assert np.abs(empirical - exact).max() < 0.005
    np.testing.assert_array_equal(rewards, small.state_rewards()[nxt])


def test_sample_step_deterministic_for_seed(small):
    states = np.arange(small.n_states)
    actions = states % small.n_actions
    a = small.sample_step(states, actions, np.random.default_rng(5))
    b = small.sample_step(states, actions, np.random.default_rng(5))
    np.testing.assert_array_equal(a[0], b[0])


def test_greedy_backup_equals_q_backup(small):
    values = np.random.default_rng(1).normal(size=small.n_states)
    q = small.q_backup(values, 0.8)
    v, policy = small.greedy_backup(values, 0.8)
    np.testing.assert_allclose(v, q.max(axis=1))
    np.testing.assert_array_equal(policy, greedy_actions(q))


def test_greedy_backup_breaks_symmetric_ties_to_the_lowest_action():
    # At the paper's size hundreds of states have actions tied by symmetry, equal in
    # exact arithmetic but not in rounding; both policy paths must pick the lowest.
    mdp = LeaderMDP(3, 2, 2)
    with_q = value_iteration(mdp, 0.9, tol=1e-6)
    without_q = value_iteration(mdp, 0.9, tol=1e-6, with_q=False)
    assert with_q.q is not None
    np.testing.assert_array_equal(without_q.policy, with_q.policy)
    q = with_q.q
    rows = np.arange(mdp.n_states)
    raw = q.argmax(axis=1)
    ties = np.flatnonzero(raw != with_q.policy)
    assert ties.size > 100
    assert (with_q.policy[ties] < raw[ties]).all()
    np.testing.assert_allclose(q[rows, with_q.policy], q[rows, raw], rtol=1e-12)


def test_value_backup_is_greedy_backup_max_bit_for_bit(small):
    big = LeaderMDP(3, 2, 2)
    for mdp in (small, big):
        values = np.random.default_rng(2).normal(size=mdp.n_states)
        best, _ = mdp.greedy_backup(values, 0.9)
        out = np.empty(mdp.n_states)
        assert mdp.value_backup(values, 0.9, out=out) is out
        np.testing.assert_array_equal(out, best)
        np.testing.assert_array_equal(mdp.value_backup(values, 0.9), best)


@pytest.mark.parametrize('params', [LeaderParams(p_recover=0.1, p_fail_standby=0.03),
                                    LeaderParams()])
def test_split_value_backup_is_the_jacobi_form_of_the_enumerated_transitions(params):
    mdp = LeaderMDP(2, 2, 1, params)
    loops = np.zeros((mdp.n_states, mdp.n_actions))
    for action in range(mdp.n_actions):
        src, dst, prob = mdp.transition_entries(action)
        back = src == dst
        np.add.at(loops[:, action], src[back], prob[back])
    # Only the actions that keep every assignment loop back, all with stay(s).
    np.testing.assert_allclose(loops[:, mdp.noop], mdp.stay_probabilities(), rtol=1e-15)
    assert ((loops == 0) | np.isclose(loops, mdp.stay_probabilities()[:, None])).all()
    values = np.random.default_rng(3).normal(0.0, 10.0, size=mdp.n_states)
    expected = split_backup(mdp.q_backup(values, 0.9), values, loops, 0.9)
    out = np.empty(mdp.n_states)
    assert mdp.split_value_backup(values, 0.9, out=out) is out
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-12)


def test_expect_result_is_not_a_reused_buffer(small):
    first = small.expect(np.ones(small.n_states))
    small.expect(np.zeros(small.n_states))
    np.testing.assert_allclose(first, 1.0)


def test_n_transitions_counts_nonzero_entries(small):
    total = sum(len(small.transition_entries(a)[0]) for a in range(small.n_actions))
    assert small.n_transitions() == total


@pytest.mark.parametrize('field', ['p_fail_hostile', 'p_discover', 'lambda_goals'])
def test_params_validated(field):
    with pytest.raises(ValueError, match=field):
        LeaderParams(**{field: -0.5})


def test_goal_partitions_validated():
    with pytest.raises(ValueError, match='goal_partitions'):
        LeaderMDP(2, 2, 2, LeaderParams(goal_partitions=(1, 3)))
