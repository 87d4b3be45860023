"""
The contract of the core's MDP models, and the helpers they share.

:class:`FactoredMDP` is what the solvers and learners need of any MDP (the
:class:`~hrl_search_core.solvers.TabularMDP` of the tests has no more);
:class:`MDPModel` is what the paper's two models, leader and member, offer on top,
under the same names, for the caches, the tables and the benchmarks. Faster forms
of a backup are optional: the ``runtime_checkable`` protocols :class:`GreedyBackup`,
:class:`ValueBackup`, :class:`SplitValueBackup`, :class:`SelfLoops` and
:class:`SparseTransitions`, which callers test with ``isinstance``.

The paper's models are too large for dense ``P[s, a, s']`` arrays (18,432
leader states, about 4.4 million member states for Fig. 3), so a model never
hands out a transition matrix. It offers the two operations the algorithms
need, each computed from the model's own factored structure:

- :meth:`FactoredMDP.q_backup`, the Bellman backup ``Q = R + gamma * E[V(s')]``
  for all states and actions at once (value and policy iteration);
- :meth:`FactoredMDP.sample_step`, one sampled transition for a batch of
  states (Q-learning episodes, vectorised over many learners).

States are integers ``0..n_states-1`` from a mixed-radix encoding of the
model's state variables; actions are integers ``0..n_actions-1`` (the paper
numbers them from 1; models document the offset).

A batch sampler may draw its uniforms as 32-bit integers, two from each 64-bit
word of the generator (:func:`uniform_bits`), and compare them with
probabilities scaled to 2^32 (:func:`bit_thresholds`), as the leader's does: a
double from ``Generator.random`` costs a whole word, and drawing words is most
of a sampled step's cost. A probability is then rounded to a multiple of
2^-32, an error below 1.2e-10.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable, TypeVar

import numpy as np
from numpy.typing import NDArray


TIE_RTOL = 1e-10
"""Greedy ties: actions whose Q is within ``TIE_RTOL * max(1, |max Q|)`` of the best.

Symmetric actions (two agents alike, two partitions alike) have equal Q in exact
arithmetic but differ by rounding (about 1e-13 relative at the paper's size), while
real differences are above 1e-8 relative there; a greedy policy takes the lowest
index among the tied actions, so it does not depend on the order of a solver's sums.
"""


class ModelTooLarge(ValueError):
    """A model's tables would be too large to allocate; one line: what, how big, what to do."""


def tie_floor(best: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    Return the least Q that ties with ``best`` (see :data:`TIE_RTOL`).

    :param best: max_a Q per state.
    :return: same shape.
    """
    return best - TIE_RTOL * np.maximum(1.0, np.abs(best))


def greedy_actions(q: NDArray[np.float64]) -> NDArray[np.int64]:
    """
    Return the greedy action of each row of Q, the lowest index among ties (:data:`TIE_RTOL`).

    :param q: Q, shape (S, A).
    :return: shape (S,).
    """
    floor = tie_floor(q.max(axis=1))
    return np.asarray((q >= floor[:, None]).argmax(axis=1), dtype=np.int64)


def unravel(states: NDArray[np.int64] | int, shape: tuple[int, ...]) -> NDArray[np.int64]:
    """
    Return the mixed-radix digits of state indices (C order, first digit most significant).

    :param states: state index or indices, shape (N,).
    :param shape: radix of each digit.
    :return: shape (len(shape), N), or (len(shape),) for one index.
    """
    return np.stack(np.unravel_index(np.asarray(states, dtype=np.int64), shape))


def ravel(digits: NDArray[np.int64] | tuple[int, ...],
          shape: tuple[int, ...]) -> NDArray[np.int64]:
    """
    Return the state indices of mixed-radix digits, the inverse of :func:`unravel`.

    :param digits: shape (len(shape), N) or (len(shape),).
    :param shape: radix of each digit.
    :return: shape (N,), or a 0-d array for one state.
    :raises ValueError: if a digit is outside its radix.
    """
    return np.asarray(np.ravel_multi_index(tuple(digits), shape), dtype=np.int64)


UNIFORM_BITS = 32
"""Bits of each uniform draw of :func:`uniform_bits`."""
_WORD_MAX = np.iinfo(np.uint64).max


def uniform_bits(rng: np.random.Generator, shape: tuple[int, ...]) -> NDArray[np.uint32]:
    """
    Draw independent uniform integers in ``[0, 2^32)``, two per 64-bit word of ``rng``.

    :param rng: source of randomness; advanced by ``ceil(size / 2)`` words.
    :param shape: shape of the result.
    :return: the draws, dtype uint32.
    """
    size = int(np.prod(shape, dtype=np.int64))
    # Full-range integers are the generator's raw words (no rejection), its cheapest draw.
    words = rng.integers(0, _WORD_MAX, size=(size + 1) // 2, dtype=np.uint64, endpoint=True)
    return words.view(np.uint32)[:size].reshape(shape)


def bit_thresholds(probabilities: NDArray[np.float64] | float
                   ) -> NDArray[np.uint32] | NDArray[np.int64]:
    """
    Scale probabilities to thresholds: ``uniform_bits(...) < t`` holds with about probability p.

    :param probabilities: values in [0, 1].
    :return: ``round(p * 2^32)``, so p = 1 always holds and p = 0 never does; uint32
        (the fast comparison with the draws) unless some p rounds to 1, else int64.
    """
    scaled = np.rint(np.asarray(probabilities, dtype=np.float64) * 2.0 ** UNIFORM_BITS)
    if scaled.size and scaled.max() >= 2.0 ** UNIFORM_BITS:
        return scaled.astype(np.int64)
    return scaled.astype(np.uint32)


class FactoredMDP(Protocol):
    """A finite discounted MDP given by its backup and sampling operators."""

    @property
    def n_states(self) -> int:
        """Return the number of states S."""
        ...

    @property
    def n_actions(self) -> int:
        """Return the number of actions A."""
        ...

    def q_backup(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """
        Return ``Q[s, a] = R(s, a) + gamma * sum_s' T(s, a, s') V(s')``.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :return: Q, shape (S, A), float64.
        """
        ...

    def sample_step(
        self,
        states: NDArray[np.int64],
        actions: NDArray[np.int64],
        rng: np.random.Generator,
    ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """
        Sample one transition for each (state, action) pair.

        :param states: shape (N,), state indices.
        :param actions: shape (N,), action indices.
        :param rng: source of randomness; the same seed gives the same samples.
        :return: (next states, shape (N,); rewards R(t+1), shape (N,)).
        """
        ...


StateT = TypeVar('StateT')
"""A model's readable state (``LeaderState``, ``MemberState``)."""


class MDPModel(FactoredMDP, Protocol[StateT]):
    """
    A paper model: a :class:`FactoredMDP` with readable states, rewards R(s) and names.

    Rewards are those of the state reached, ``R(t+1) = R(s')``, so
    ``Q(s, a) = E[R(s') + gamma V(s') | s, a]``.
    """

    @property
    def shape(self) -> tuple[int, ...]:
        """Return the radix of each digit of the state encoding (:func:`ravel`)."""
        ...

    def encode(self, state: StateT) -> int:
        """Return the index of a readable state."""
        ...

    def decode(self, index: int) -> StateT:
        """Return the readable state of an index."""
        ...

    def state_rewards(self) -> NDArray[np.float64]:
        """Return R(s) of every state, shape (S,)."""
        ...

    def state_reward(self, state: StateT) -> float:
        """Return R(s) of one readable state."""
        ...

    def transition(self, state: StateT, action: int) -> list[tuple[StateT, float]]:
        """Return the next states with their probabilities (the reference, not fast)."""
        ...

    def initial_state(self) -> StateT:
        """Return the model's default starting state."""
        ...

    def action_name(self, action: int) -> str:
        """Return an action's name, with the paper's 1-based number."""
        ...


@runtime_checkable
class GreedyBackup(Protocol):
    """A model that returns ``(max_a Q, greedy action)`` without storing Q."""

    def greedy_backup(self, values: NDArray[np.float64], gamma: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return ``(max_a Q, lowest greedy action)``, ties by :data:`TIE_RTOL`."""
        ...


@runtime_checkable
class ValueBackup(Protocol):
    """A model that returns ``max_a Q`` alone, into a given array."""

    def value_backup(self, values: NDArray[np.float64], gamma: float,
                     out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Return ``max_a Q`` per state (written into ``out`` if given)."""
        ...


@runtime_checkable
class SplitValueBackup(Protocol):
    """A model that computes the split (Jacobi) backup itself, see ``solvers.split_backup``."""

    def split_value_backup(self, values: NDArray[np.float64], gamma: float,
                           out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Return the split backup of ``values`` (written into ``out`` if given)."""
        ...


@runtime_checkable
class SelfLoops(Protocol):
    """A model that gives ``P(s | s, a)``, from which a solver makes the split backup."""

    def self_loop_probabilities(self) -> NDArray[np.float64]:
        """Return ``P(s | s, a)``, shape (S, A)."""
        ...


@runtime_checkable
class SparseTransitions(Protocol):
    """A model that lists its nonzero T(s, a, s') (small sizes) and counts them (any size)."""

    def transition_entries(self, action: int, states: NDArray[np.int64] | None = None
                           ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
        """Return ``(s, s', T(s, action, s'))`` over ``states`` (all if None)."""
        ...

    def n_transitions(self) -> int:
        """Return the number of (s, a, s') with T > 0."""
        ...
