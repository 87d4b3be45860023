"""
The leader model's batch sampler: one transition for many (state, action) pairs at once.

Every factor of Fig. 2 is tabulated once as 32-bit thresholds
(:func:`~hrl_search_core.mdp.bit_thresholds`) over the context it depends on, so a
sampled step is a few lookups, comparisons with 32-bit draws and integer arithmetic on
the mixed radix of :class:`~hrl_search_core.leader.model.LeaderModel`, which it reads
only through its public attributes.
"""

from __future__ import annotations

from typing import Any, TYPE_CHECKING

from hrl_search_core.leader.model import ActionKind
from hrl_search_core.mdp import bit_thresholds, uniform_bits
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.leader.model import LeaderModel

# Partition status "unknown" as a plain int: numpy takes an IntEnum as a strong int64.
_UNKNOWN = BlockStatus.UNKNOWN.value


class LeaderSampler:
    """
    Samples the leader model's transitions in batches; its lookup tables are built on first use.

    :param model: the model; read, never changed.
    """

    def __init__(self, model: LeaderModel) -> None:
        """Keep the model and the place values of its digit groups."""
        self.model = model
        p, r, q = model.n_agents, model.n_partitions, model.n_goals
        self._rewards = model.state_rewards()
        self._tables: dict[str, NDArray[np.integer[Any]]] | None = None
        # Place values of the digit groups, for sample_step's integer updates.
        place_b = 3 ** np.arange(r - 1, -1, -1, dtype=np.int64)
        self._b_steps = np.stack([2 * place_b, -place_b], axis=1).reshape(-1)
        self._a_bits = 1 << np.arange(p - 1, -1, -1, dtype=np.int64)
        self._g_bits = 1 << np.arange(q - 1, -1, -1, dtype=np.int64)

    def _lookup_tables(self) -> dict[str, NDArray[np.integer[Any]]]:
        """
        Return the lookup tables of :meth:`sample_step`, built once.

        A state index splits as ``(cs * 2^p 3^r + ab) * 2^q + g`` with ``cs`` the
        (C, Sb) digits, ``ab = a * 3^r + b`` the A and B digits and ``g`` the G
        digits. Every factor's probability is a function of the context
        ``x = cs' * 2^p 3^r + ab`` (cs' after the action) or, for A, of ``x`` with B
        already moved, so each is tabulated as the threshold its 32-bit uniform
        draw is compared with (:func:`~hrl_search_core.mdp.bit_thresholds`):

        - ``post[cs * A + action]``: cs' after the action, times ``2^p 3^r``;
        - ``reveal[2 j, x]``, ``reveal[2 j + 1, x]``: partition j is revealed below the
          first threshold and revealed friendly below the second (0 once known), and
          ``reveal[2 r + k, x]``: goal k is achieved below it;
        - ``fail[i, x']``: agent i's draw flips a_i below it (P(fail) if it works,
          P(recover) if it has failed).
        """
        if self._tables is not None:
            return self._tables
        p, r, q = self.model.n_agents, self.model.n_partitions, self.model.n_goals
        n_a, n_b = 2 ** p, 3 ** r
        n_cs = (2 * r) ** p
        cs_digits = np.stack(np.unravel_index(np.arange(n_cs), (r, 2) * p))
        post = np.empty((n_cs, self.model.n_actions), dtype=np.int64)
        for action in range(self.model.n_actions):
            d = cs_digits.copy()
            kind, agent, partition = self.model.decode_action(action)
            if kind is ActionKind.ASSIGN:
                d[2 * agent], d[2 * agent + 1] = partition, 1
            elif kind is ActionKind.STANDBY:
                d[2 * agent + 1] = 0
            post[:, action] = np.ravel_multi_index(tuple(d), (r, 2) * p)
        # The digits of every context x, shape (digits, n_cs, n_a, n_b).
        grid = np.indices((n_cs, n_a, n_b)).reshape(3, -1)
        c, sb = cs_digits[0::2][:, grid[0]], cs_digits[1::2][:, grid[0]]
        a = np.stack(np.unravel_index(grid[1], (2,) * p))
        b = np.stack(np.unravel_index(grid[2], (3,) * r))
        thresholds = []
        for j in range(r):
            disc = np.where(b[j] == _UNKNOWN, self.model.discover_prob(j, a, c, sb), 0.0)
            thresholds += [disc, disc * self.model.params.p_friendly]
        thresholds += [self.model.goal_prob(k, a, c, sb) for k in range(q)]
        fail = [np.where(a[i] == 1, self.model.fail_prob(b[c[i], np.arange(b.shape[1])], sb[i]),
                         self.model.params.p_recover) for i in range(p)]
        self._tables = {'post': post.reshape(-1) * (n_a * n_b),
                        'reveal': bit_thresholds(np.stack(thresholds)),
                        'fail': bit_thresholds(np.stack(fail))}
        return self._tables

    def sample_step(self, states: NDArray[np.int64], actions: NDArray[np.int64],
                    rng: np.random.Generator) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """
        Sample one transition for each (state, action) pair from the factors of Fig. 2.

        One 32-bit uniform draw per factor (r partitions, p agents, q goals), in
        that order (:func:`~hrl_search_core.mdp.uniform_bits`), each compared with
        a tabulated threshold (:meth:`_lookup_tables`); the digits move by integer
        arithmetic on the mixed radix.

        :param states: shape (N,), state indices.
        :param actions: shape (N,), action indices.
        :param rng: source of randomness.
        :return: (next states, shape (N,); rewards R(s'), shape (N,)).
        """
        p, r, q = self.model.n_agents, self.model.n_partitions, self.model.n_goals
        tab = self._lookup_tables()
        n_b, n_ab = 3 ** r, 2 ** p * 3 ** r
        states = np.asarray(states, dtype=np.int64)
        u = uniform_bits(rng, (r + p + q, len(states)))
        # Floor division and masks: np.divmod is several times slower here.
        cs = states // (n_ab << q)
        abg = states - cs * (n_ab << q)
        ab = abg >> q
        x = tab['post'][cs * self.model.n_actions + np.asarray(actions, dtype=np.int64)] + ab
        thresholds = np.take(tab['reveal'], x, axis=1)
        revealed = u[:r, None] < thresholds[:2 * r].reshape(r, 2, -1)
        moved = x + self._weighted(revealed.reshape(2 * r, -1), self._b_steps)
        flips = u[r:r + p] < np.take(tab['fail'], moved, axis=1)
        a = ab // n_b
        nxt = (moved + ((a ^ self._weighted(flips, self._a_bits)) - a) * n_b) << q
        achieved = u[r + p:] < thresholds[2 * r:]
        nxt |= (abg & ((1 << q) - 1)) | self._weighted(achieved, self._g_bits)
        return nxt, self._rewards[nxt]

    @staticmethod
    def _weighted(flags: NDArray[np.bool_],
                  weights: NDArray[np.int64]) -> NDArray[np.signedinteger[Any]]:
        """Return ``sum_k weights[k] * flags[k]`` for flags of shape (K, N), in small integers."""
        # Two-byte sums cut the memory traffic of int64 ones; the callers' int64
        # arithmetic widens them as it goes.
        dtype = np.int16 if int(np.abs(weights).sum()) < 2 ** 15 else np.int64
        total: NDArray[np.signedinteger[Any]] = np.zeros(flags.shape[1], dtype=dtype)
        for row, weight in zip(flags, weights.astype(dtype)):
            np.add(total, row * weight, out=total)
        return total
