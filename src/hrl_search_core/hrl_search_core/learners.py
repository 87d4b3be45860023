"""
Tabular Q-learning, eq. (7), and the paper's proposed update, eq. (8).

Eq. (8) replaces ``max_a Q_t(s', a)`` by a state value ``V(s')``. The paper
defines V only as "the expected overall value of states under given policy";
our reading: V is a fixed table given by the caller, by default the MDP
solution's values (the value of the MDP policy, which section 4.2's learners
"take references from"). With V = max_a Q it would be eq. (7) again.

Two learners share the two update functions:

- :class:`QLearner`, one table and one transition at a time, for the nodes;
- :func:`train_batch`, many episodes stepped together as numpy arrays over one
  shared table, sampling the model's own ``sample_step``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import logging

from hrl_search_core.mdp import FactoredMDP
import numpy as np
from numpy.typing import NDArray


_LOG = logging.getLogger(__name__)

Index = int | NDArray[np.int64]
"""One state or action index, or an array of them."""
Scalars = float | NDArray[np.float64]
"""One reward, or an array of them."""
Flags = bool | NDArray[np.bool_]
"""One terminated flag, or an array of them."""

RULES = ('eq7', 'eq8')
"""Update rules: ``'eq7'`` bootstraps on max_a Q(s', a), ``'eq8'`` on a given V(s')."""


def q_learning_update(q: NDArray[np.float64], s: Index, a: Index, r: Scalars, s_next: Index,
                      terminated: Flags, alpha: float, gamma: float,
                      next_max: NDArray[np.float64] | None = None) -> Scalars:
    """
    Apply eq. (7) in place: ``Q(s,a) += alpha [R(t+1) + gamma max_a' Q(s',a') - Q(s,a)]``.

    Works on one transition (ints) or a batch (arrays of equal shape); in a batch
    every target reads Q before the batch's writes, and if one (s, a) appears
    twice only its last write is kept. A terminated transition bootstraps on 0.
    :class:`QLearner` and :func:`train_batch` both apply eq. (7) through this function.

    :param q: Q, shape (S, A) (any layout, e.g. the transposed view of an action-major
        table), updated in place.
    :param s: state(s).
    :param a: action(s).
    :param r: reward(s) R(t+1).
    :param s_next: next state(s).
    :param terminated: True where s_next is terminal (truncation is not termination).
    :param alpha: learning rate in (0, 1].
    :param gamma: discount factor in [0, 1].
    :param next_max: ``max_a' Q(s', a')`` of every state, shape (S,), if the caller has
        it from the same Q (the batch trainer's snapshot); else taken from ``q``.
    :return: the TD error(s) before the update.
    """
    bootstrap = q[s_next].max(axis=-1) if next_max is None else next_max[s_next]
    return _td_step(q, s, a, r, bootstrap, terminated, alpha, gamma)


def value_update(q: NDArray[np.float64], s: Index, a: Index, r: Scalars, s_next: Index,
                 terminated: Flags, alpha: float, gamma: float,
                 values: NDArray[np.float64]) -> Scalars:
    """
    Apply eq. (8) in place: ``Q(s,a) += alpha [R(t+1) + gamma V(s') - Q(s,a)]``.

    Same conventions as :func:`q_learning_update`; ``values`` is the fixed V of the
    module docstring's reading (by default the MDP solution's values).
    :class:`QLearner` and :func:`train_batch` both apply eq. (8) through this function.

    :param q: Q, shape (S, A), updated in place.
    :param s: state(s).
    :param a: action(s).
    :param r: reward(s) R(t+1).
    :param s_next: next state(s).
    :param terminated: True where s_next is terminal.
    :param alpha: learning rate in (0, 1].
    :param gamma: discount factor in [0, 1].
    :param values: V, shape (S,).
    :return: the TD error(s) before the update.
    """
    return _td_step(q, s, a, r, values[s_next], terminated, alpha, gamma)


def _td_step(q: NDArray[np.float64], s: Index, a: Index, r: Scalars, bootstrap: Scalars,
             terminated: Flags, alpha: float, gamma: float) -> Scalars:
    """Move Q(s, a) a step alpha towards ``r + gamma * bootstrap`` (0 if terminated)."""
    if isinstance(terminated, bool):
        # One flag for all: no np.where, which costs a microsecond on one transition.
        target = r + gamma * (0.0 if terminated else bootstrap)
    else:
        target = np.asarray(r) + gamma * np.where(terminated, 0.0, bootstrap)
    current = q[s, a]
    td = target - current
    q[s, a] = current + alpha * td
    return td


@dataclass(frozen=True)
class EpsilonSchedule:
    """Linear epsilon decay for epsilon-greedy exploration: start, then end after decay_steps."""

    start: float = 1.0
    """Exploration probability at step 0, in [0, 1]."""
    end: float = 0.05
    """Exploration probability from ``decay_steps`` on, in [0, 1]."""
    decay_steps: int = 10_000
    """Steps over which epsilon moves linearly from start to end (0: always end)."""

    def __post_init__(self) -> None:
        """
        Check the schedule.

        :raises ValueError: if a probability is outside [0, 1] or decay_steps < 0.
        """
        if not (0.0 <= self.start <= 1.0 and 0.0 <= self.end <= 1.0):
            raise ValueError(f'epsilon must be in [0, 1], got {self.start}, {self.end}')
        if self.decay_steps < 0:
            raise ValueError(f'decay_steps must be >= 0, got {self.decay_steps}')

    def value(self, step: int) -> float:
        """
        Return epsilon at a step.

        :param step: steps taken so far (>= 0).
        :return: epsilon.
        """
        if step >= self.decay_steps:
            return self.end
        return self.start + (self.end - self.start) * step / self.decay_steps


@dataclass(frozen=True)
class LearnerConfig:
    """Hyper-parameters of a Q-learner (the paper gives none)."""

    alpha: float = 0.1
    """Learning rate alpha_t of eq. (7)/(8), in (0, 1]."""
    gamma: float = 0.9
    """Discount factor, in [0, 1)."""
    rule: str = 'eq7'
    """``'eq7'`` (max_a Q(s', a)) or ``'eq8'`` (fixed V(s'), see the module docstring)."""
    epsilon: EpsilonSchedule = field(default_factory=EpsilonSchedule)
    """Exploration schedule, by learner step."""

    def __post_init__(self) -> None:
        """
        Check the values.

        :raises ValueError: if alpha, gamma or rule is out of range.
        """
        if not 0.0 < self.alpha <= 1.0:
            raise ValueError(f'alpha must be in (0, 1], got {self.alpha}')
        if not 0.0 <= self.gamma < 1.0:
            raise ValueError(f'gamma must be in [0, 1), got {self.gamma}')
        if self.rule not in RULES:
            raise ValueError(f'rule must be one of {RULES}, got {self.rule!r}')


def _initial_table(n_states: int, n_actions: int,
                   q_init: NDArray[np.float64] | None) -> NDArray[np.float64]:
    if q_init is None:
        return np.zeros((n_states, n_actions))
    q = np.array(q_init, dtype=np.float64)
    if q.shape != (n_states, n_actions):
        raise ValueError(f'q_init has shape {q.shape}, expected {(n_states, n_actions)}')
    return q


def _check_values(rule: str, values: NDArray[np.float64] | None,
                  n_states: int) -> NDArray[np.float64] | None:
    if rule != 'eq8':
        return None
    if values is None:
        raise ValueError("rule 'eq8' needs values V(s), e.g. the MDP solution's values")
    v = np.asarray(values, dtype=np.float64)
    if v.shape != (n_states,):
        raise ValueError(f'values has shape {v.shape}, expected ({n_states},)')
    return v


class QLearner:
    """
    One tabular Q-learner stepped one transition at a time (the member and leader nodes).

    Q starts from zeros or from a given table (e.g. ``Solution.q`` of the MDP).
    """

    def __init__(self, n_states: int, n_actions: int, config: LearnerConfig | None = None,
                 q_init: NDArray[np.float64] | None = None,
                 values: NDArray[np.float64] | None = None) -> None:
        """
        Create the learner.

        :param n_states: S.
        :param n_actions: A.
        :param config: hyper-parameters; defaults to ``LearnerConfig()``.
        :param q_init: initial Q, shape (S, A), copied; zeros if None.
        :param values: V for ``rule='eq8'``, shape (S,).
        :raises ValueError: if a shape is wrong or eq8 is asked for without values.
        """
        self.config = config if config is not None else LearnerConfig()
        self.q = _initial_table(n_states, n_actions, q_init)
        """Q, shape (S, A)."""
        self._values = _check_values(self.config.rule, values, n_states)
        self.steps = 0
        """Updates applied so far (drives the epsilon schedule)."""
        self._n_actions = n_actions

    @property
    def epsilon(self) -> float:
        """Exploration probability at the current step."""
        return self.config.epsilon.value(self.steps)

    def act(self, s: int, rng: np.random.Generator) -> int:
        """
        Choose an action epsilon-greedily (greedy ties go to the lowest index).

        :param s: state index.
        :param rng: source of randomness.
        :return: action index.
        """
        if rng.random() < self.epsilon:
            return int(rng.integers(self._n_actions))
        return int(self.q[s].argmax())

    def greedy(self, s: int) -> int:
        """
        Return the greedy action.

        :param s: state index.
        :return: ``argmax_a Q(s, a)``.
        """
        return int(self.q[s].argmax())

    def update(self, s: int, a: int, r: float, s_next: int, terminated: bool = False) -> float:
        """
        Apply one eq. (7) or eq. (8) update.

        :param s: state.
        :param a: action taken.
        :param r: reward R(t+1).
        :param s_next: state reached.
        :param terminated: s_next is terminal (bootstrap on 0); not for truncation.
        :return: the TD error before the update.
        """
        cfg = self.config
        if self._values is not None:
            td = value_update(self.q, s, a, r, s_next, terminated, cfg.alpha, cfg.gamma,
                              self._values)
        else:
            td = q_learning_update(self.q, s, a, r, s_next, terminated, cfg.alpha, cfg.gamma)
        self.steps += 1
        return float(td)


def _argmax_rows(table: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """
    Return ``(table.argmax(axis=0), table.max(axis=0))`` for a table of shape (A, S) without NaN.

    numpy's argmax over the leading axis of a C-ordered table is slow; the max is
    fast, and the first row equal to it is found with one pass per row.
    """
    best = table.max(axis=0)
    arg = np.full(table.shape[1], table.shape[0] - 1, dtype=np.int64)
    for row in range(table.shape[0] - 2, -1, -1):
        arg = np.where(table[row] == best, row, arg)
    return arg, best


@dataclass(frozen=True)
class BatchResult:
    """The result of :func:`train_batch`."""

    q: NDArray[np.float64]
    """Learned Q, shape (S, A)."""
    updates: int
    """TD updates computed (n_envs * n_steps)."""
    episodes: int
    """Episodes started."""
    stderr: NDArray[np.float64] | None = None
    """With ``measure_noise``: each entry's standard error, shape (S, A) (:func:`eq8_noise`)."""


def train_batch(mdp: FactoredMDP, config: LearnerConfig, *, n_envs: int, n_steps: int,
                rng: np.random.Generator, episode_length: int = 100,
                q_init: NDArray[np.float64] | None = None,
                values: NDArray[np.float64] | None = None,
                start_states: NDArray[np.int64] | None = None,
                measure_noise: bool = False) -> BatchResult:
    """
    Train one shared Q-table on ``n_envs`` episodes stepped together.

    Each step every environment acts epsilon-greedily on the same Q snapshot,
    samples ``mdp.sample_step``, and applies eq. (7) or (8) as one batch (see
    :func:`q_learning_update` for collisions; with many more (s, a) pairs than
    environments they are rare and each kept update is a valid sample).
    Episodes are truncated after ``episode_length`` steps, never terminated, and
    restart from ``start_states`` (uniform over them) or uniform random states.
    Deterministic for a seeded ``rng``.

    :param mdp: the model to sample.
    :param config: hyper-parameters; epsilon is scheduled by batch step.
    :param n_envs: environments stepped together (>= 1).
    :param n_steps: batch steps (>= 0); the number of updates is n_envs * n_steps.
    :param rng: source of randomness.
    :param episode_length: steps before an episode is truncated and restarted (>= 1).
    :param q_init: initial Q, shape (S, A); zeros if None.
    :param values: V for ``rule='eq8'``, shape (S,).
    :param start_states: states episodes start from, shape (K,); uniform random if None.
    :param measure_noise: also count each pair's targets and their spread and return the
        table's standard errors (:func:`eq8_noise`; ``rule='eq8'`` only). Draws nothing:
        the table is the same with and without.
    :return: the learned table and counts.
    :raises ValueError: if an argument is out of range.
    """
    if measure_noise and config.rule != 'eq8':
        raise ValueError("measure_noise needs rule 'eq8' (targets that do not depend on Q)")
    if n_envs < 1 or n_steps < 0 or episode_length < 1:
        raise ValueError(f'need n_envs >= 1, n_steps >= 0, episode_length >= 1; got '
                         f'{n_envs}, {n_steps}, {episode_length}')
    n_s, n_a = mdp.n_states, mdp.n_actions
    q = _initial_table(n_s, n_a, q_init)
    v = _check_values(config.rule, values, n_s)
    # Action-major copy: a column gather per action is contiguous, and the full-table
    # max/argmax over actions is a cheap reduction over the outer axis.
    qt = np.ascontiguousarray(q.T)
    q_view = qt.T  # the same table as (S, A), as the update functions index it
    # With fewer table entries than environments, max/argmax of the whole snapshot
    # costs less than gathering rows; both are exact for the step.
    whole_table = n_s * n_a <= 4 * n_envs

    def restart() -> NDArray[np.int64]:
        if start_states is None:
            return rng.integers(0, n_s, size=n_envs, dtype=np.int64)
        picks = rng.integers(0, len(start_states), size=n_envs)
        return np.asarray(start_states, dtype=np.int64)[picks]

    states = restart()
    episodes = n_envs
    moments = np.zeros((3, n_s, n_a)) if measure_noise else None
    for step in range(n_steps):
        if step and step % episode_length == 0:
            states = restart()
            episodes += n_envs
        eps = config.epsilon.value(step)
        if whole_table:
            greedy_table, max_table = _argmax_rows(qt)
            greedy = greedy_table[states]
        else:
            greedy = np.take(qt, states, axis=1).argmax(axis=0)
        explore = rng.random(n_envs) < eps
        actions = np.where(explore, rng.integers(0, n_a, size=n_envs), greedy)
        nxt, rewards = mdp.sample_step(states, actions, rng)
        # Episodes are truncated, never terminated, so every target bootstraps.
        if v is not None:
            if moments is not None:
                targets = rewards + config.gamma * v[nxt]
                np.add.at(moments[0], (states, actions), 1.0)
                np.add.at(moments[1], (states, actions), targets)
                np.add.at(moments[2], (states, actions), targets * targets)
            value_update(q_view, states, actions, rewards, nxt, False, config.alpha,
                         config.gamma, v)
        else:
            q_learning_update(q_view, states, actions, rewards, nxt, False, config.alpha,
                              config.gamma, max_table if whole_table else None)
        states = nxt
    return BatchResult(q=np.ascontiguousarray(qt.T), updates=n_envs * n_steps,
                       episodes=episodes,
                       stderr=None if moments is None else eq8_noise(
                           moments[0], moments[1], moments[2], config.alpha))


def eq8_noise(counts: NDArray[np.float64], total: NDArray[np.float64],
              total_sq: NDArray[np.float64], alpha: float) -> NDArray[np.float64]:
    """
    Return the standard error of each entry of a table trained with eq. (8) at a constant rate.

    Eq. (8) bootstraps on a fixed V, so a pair's targets ``t_k = r + gamma V(s')`` are
    independent draws with a mean ``mu`` that does not depend on Q. After n updates at rate
    alpha from ``Q_0``, ``Q_n - E[Q_n] = sum_k alpha (1 - alpha)^(n-k) (t_k - mu)``, whose
    variance is ``sigma^2 alpha^2 (1 - (1 - alpha)^(2n)) / (1 - (1 - alpha)^2)``: the
    table's noise, which a constant rate never averages away. ``sigma`` is the pair's
    sample standard deviation of its targets where it has two or more, else the pooled one
    (the root mean of the pairs' variances, weighted by their degrees of freedom). A pair
    never updated has no noise (it is ``Q_0``). In :func:`train_batch` a pair drawn twice in
    one batch step is updated once; counting both overstates n, which only matters while
    ``(1 - alpha)^(2n)`` is not yet small.

    :param counts: targets per pair, shape (S, A).
    :param total: their sum per pair.
    :param total_sq: the sum of their squares per pair.
    :param alpha: the constant learning rate in (0, 1].
    :return: the standard errors, shape (S, A).
    """
    many = counts > 1
    n = counts[many]
    mean = total[many] / n
    variance = np.zeros(counts.shape)
    variance[many] = np.maximum(total_sq[many] - n * mean * mean, 0.0) / (n - 1)
    pooled = float((variance[many] * (n - 1)).sum() / (n - 1).sum()) if many.any() else 0.0
    variance[(counts > 0) & ~many] = pooled
    decay = (1.0 - alpha) ** 2
    gain = alpha * alpha * (1.0 - decay ** counts) / (1.0 - decay)
    return np.sqrt(variance * gain)
