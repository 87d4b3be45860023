"""
The interface every MDP model of the core offers to the solvers and learners.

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
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray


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
