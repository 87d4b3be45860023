"""Tests of eq. (7), eq. (8), the per-step learner and the batch trainer."""

from hrl_search_core.leader import LeaderMDP
from hrl_search_core.learners import (_argmax_rows, EpsilonSchedule, eq8_noise, LearnerConfig,
                                      q_learning_update, QLearner, train_batch, value_update)
from hrl_search_core.solvers import TabularMDP, value_iteration
import numpy as np
import pytest


def test_eq7_by_hand():
    q = np.array([[1.0, 2.0], [3.0, 5.0]])
    q_learning_update(q, 0, 1, 1.5, 1, False, 0.5, 0.9)
    # 2 + 0.5 * (1.5 + 0.9 * 5 - 2) = 4
    assert q[0, 1] == pytest.approx(4.0)
    q_learning_update(q, 1, 0, 1.0, 0, True, 0.5, 0.9)
    assert q[1, 0] == pytest.approx(3.0 + 0.5 * (1.0 - 3.0))


def test_eq8_by_hand():
    q = np.array([[1.0, 2.0], [3.0, 5.0]])
    values = np.array([0.0, 10.0])
    value_update(q, 0, 0, 1.0, 1, False, 0.25, 0.5, values)
    # 1 + 0.25 * (1 + 0.5 * 10 - 1) = 2.25 (V(s') = 10, not max Q = 5)
    assert q[0, 0] == pytest.approx(2.25)


def test_per_step_learner_matches_update_function():
    learner = QLearner(2, 2, LearnerConfig(alpha=0.5, gamma=0.9),
                       q_init=np.array([[1.0, 2.0], [3.0, 5.0]]))
    td = learner.update(0, 1, 1.5, 1)
    assert td == pytest.approx(4.0) and learner.q[0, 1] == pytest.approx(4.0)
    assert learner.steps == 1


def test_per_step_learner_eq8_by_hand():
    # The member node's rule: bootstrap on the given V(s'), not on max_a Q(s', a).
    learner = QLearner(2, 2, LearnerConfig(alpha=0.25, gamma=0.5, rule='eq8'),
                       q_init=np.array([[1.0, 2.0], [3.0, 5.0]]),
                       values=np.array([0.0, 10.0]))
    td = learner.update(0, 0, 1.0, 1)
    # td = 1 + 0.5 * 10 - 1 = 5; Q(0, 0) = 1 + 0.25 * 5 = 2.25
    assert td == pytest.approx(5.0) and learner.q[0, 0] == pytest.approx(2.25)
    assert learner.update(1, 1, 2.0, 0, terminated=True) == pytest.approx(2.0 - 5.0)
    assert learner.q[1, 1] == pytest.approx(5.0 + 0.25 * (2.0 - 5.0))


def _chain(n_states: int) -> TabularMDP:
    """Every action leads from s to s + 1 (the last state keeps itself); R(s, a) = s + a / 2."""
    transition = np.zeros((n_states, 2, n_states))
    for s in range(n_states):
        transition[s, :, min(s + 1, n_states - 1)] = 1.0
    reward = np.arange(n_states)[:, None] + np.array([[0.0, 0.5]])
    return TabularMDP(transition, reward)


@pytest.mark.parametrize('n_states', [2, 3])
def test_batch_trainer_eq7_by_hand(n_states):
    # One environment, one greedy step from state 0; 2 states take the whole-table
    # max path of the trainer, 3 the row-gather path.
    q_init = np.array([[1.0, 2.0], [3.0, 5.0], [0.0, 0.0]])[:n_states]
    config = LearnerConfig(alpha=0.5, gamma=0.9, epsilon=EpsilonSchedule(0.0, 0.0, 0))
    result = train_batch(_chain(n_states), config, n_envs=1, n_steps=1,
                         rng=np.random.default_rng(0), q_init=q_init,
                         start_states=np.array([0]))
    # Greedy in 0 is action 1 (Q 2 > 1), reward 0.5, next state 1 with max Q 5:
    # 2 + 0.5 * (0.5 + 0.9 * 5 - 2) = 3.5.
    expected = q_init.copy()
    expected[0, 1] = 3.5
    np.testing.assert_allclose(result.q, expected)


def test_batch_trainer_eq8_by_hand():
    q_init = np.array([[1.0, 2.0], [3.0, 5.0]])
    config = LearnerConfig(alpha=0.25, gamma=0.5, rule='eq8',
                           epsilon=EpsilonSchedule(0.0, 0.0, 0))
    result = train_batch(_chain(2), config, n_envs=1, n_steps=1,
                         rng=np.random.default_rng(0), q_init=q_init,
                         values=np.array([0.0, 10.0]), start_states=np.array([0]))
    # Action 1, reward 0.5, V(1) = 10: 2 + 0.25 * (0.5 + 0.5 * 10 - 2) = 2.875.
    expected = q_init.copy()
    expected[0, 1] = 2.875
    np.testing.assert_allclose(result.q, expected)


def test_eq8_needs_values():
    with pytest.raises(ValueError, match='values'):
        QLearner(2, 2, LearnerConfig(rule='eq8'))


def test_epsilon_schedule():
    sched = EpsilonSchedule(1.0, 0.1, 10)
    assert sched.value(0) == 1.0 and sched.value(5) == pytest.approx(0.55)
    assert sched.value(100) == 0.1


def test_act_greedy_when_epsilon_zero():
    learner = QLearner(1, 3, LearnerConfig(epsilon=EpsilonSchedule(0.0, 0.0, 0)),
                       q_init=np.array([[0.0, 2.0, 1.0]]))
    rng = np.random.default_rng(0)
    assert {learner.act(0, rng) for _ in range(20)} == {1}


def test_argmax_rows_matches_numpy_with_ties():
    table = np.random.default_rng(0).integers(0, 3, size=(5, 200)).astype(np.float64)
    arg, best = _argmax_rows(table)
    np.testing.assert_array_equal(arg, table.argmax(axis=0))
    np.testing.assert_array_equal(best, table.max(axis=0))


def test_batch_deterministic_for_seed():
    mdp = LeaderMDP(2, 2, 1)
    cfg = LearnerConfig(epsilon=EpsilonSchedule(1.0, 0.1, 20))
    runs = [train_batch(mdp, cfg, n_envs=500, n_steps=40, rng=np.random.default_rng(7)).q
            for _ in range(2)]
    np.testing.assert_array_equal(runs[0], runs[1])
    other = train_batch(mdp, cfg, n_envs=500, n_steps=40, rng=np.random.default_rng(8)).q
    assert not np.array_equal(runs[0], other)


def test_batch_eq8_learns_mdp_policy():
    mdp = LeaderMDP(1, 2, 1)
    sol = value_iteration(mdp, 0.9)
    assert sol.q is not None
    cfg = LearnerConfig(alpha=0.02, rule='eq8', epsilon=EpsilonSchedule(1.0, 1.0, 0))
    # Episodes of one step from uniform states: every (s, a) is updated ~1400 times.
    res = train_batch(mdp, cfg, n_envs=2000, n_steps=400, rng=np.random.default_rng(0),
                      values=sol.values, episode_length=1)
    assert res.updates == 800_000
    # A constant alpha leaves noise of a few percent of |Q| around the fixed point.
    assert np.abs(res.q - sol.q).max() < 0.05 * np.abs(sol.q).max()


def test_eq8_noise_by_hand():
    # Pair (0, 0): no target; (0, 1): one; (1, 0): targets 1, 3; (1, 1): targets 0, 0, 3.
    counts = np.array([[0.0, 1.0], [2.0, 3.0]])
    total = np.array([[0.0, 2.0], [4.0, 3.0]])
    total_sq = np.array([[0.0, 4.0], [10.0, 9.0]])
    # Sample variances 2 and 3; pooled (1 * 2 + 2 * 3) / 3 = 8/3 for the single target.
    # At alpha 0.5 the gain alpha^2 (1 - 0.25^n) / 0.75 is 1/4, 5/16, 21/64 for n = 1, 2, 3.
    expected = np.sqrt([[0.0, 8 / 3 / 4], [2 * 5 / 16, 3 * 21 / 64]])
    np.testing.assert_allclose(eq8_noise(counts, total, total_sq, 0.5), expected)


def _coin() -> TabularMDP:
    """Two states; each action goes to either with probability 1/2; no reward."""
    return TabularMDP(np.full((2, 2, 2), 0.5), np.zeros((2, 2)))


def test_measured_noise_is_the_spread_of_the_trained_table():
    # With V = (0, 10) and gamma 0.5 each target is 0 or 5: the limit of eq. (8) is 2.5
    # everywhere, and the table's deviations from it are the noise the training measures.
    values = np.array([0.0, 10.0])
    config = LearnerConfig(alpha=0.1, gamma=0.5, rule='eq8',
                           epsilon=EpsilonSchedule(1.0, 1.0, 0))
    deviations, stderrs = [], []
    for seed in range(200):
        result = train_batch(_coin(), config, n_envs=4, n_steps=100,
                             rng=np.random.default_rng(seed), q_init=np.full((2, 2), 2.5),
                             values=values, measure_noise=True)
        assert result.stderr is not None
        deviations.append(result.q - 2.5)
        stderrs.append(result.stderr)
    spread, measured = np.std(deviations), np.sqrt(np.mean(np.square(stderrs)))
    assert measured == pytest.approx(spread, rel=0.1)
    # about 100 updates of each pair: sigma alpha sqrt((1 - 0.81^100) / 0.19) = 0.57
    assert measured == pytest.approx(2.5 * 0.1 / np.sqrt(0.19), rel=0.05)


def test_measuring_the_noise_changes_nothing_in_the_table():
    config = LearnerConfig(alpha=0.1, gamma=0.5, rule='eq8', epsilon=EpsilonSchedule(1, 1, 0))
    runs = [train_batch(_coin(), config, n_envs=4, n_steps=50, rng=np.random.default_rng(1),
                        values=np.array([0.0, 10.0]), measure_noise=measure)
            for measure in (False, True)]
    assert np.array_equal(runs[0].q, runs[1].q) and runs[0].stderr is None
    with pytest.raises(ValueError, match='measure_noise'):
        train_batch(_coin(), LearnerConfig(), n_envs=1, n_steps=1,
                    rng=np.random.default_rng(0), measure_noise=True)
