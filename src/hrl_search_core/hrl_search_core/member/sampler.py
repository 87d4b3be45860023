"""
The member model's batch sampler: one transition for many (state, action) pairs at once.

It reads :class:`~hrl_search_core.member.model.MemberModel` only through its public
attributes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hrl_search_core.mdp import ravel, unravel
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.member.model import MemberModel

# Block status digits as plain ints: numpy takes an IntEnum as a strong int64.
_UNKNOWN, _FRIENDLY, _HAZARDOUS = (s.value for s in BlockStatus)


class MemberSampler:
    """
    Samples the member model's transitions in batches.

    :param model: the model; read, never changed.
    """

    def __init__(self, model: MemberModel) -> None:
        """Keep the model."""
        self.model = model

    def sample_step(
        self,
        states: NDArray[np.int64],
        actions: NDArray[np.int64],
        rng: np.random.Generator,
    ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """
        Sample one transition for each (state, action) pair, vectorised.

        Draws ``3 + q`` uniforms per pair (observation, status, fault, each goal),
        so the same seed and inputs give the same samples.

        :param states: shape (N,), state indices.
        :param actions: shape (N,), action indices 0..4.
        :param rng: source of randomness.
        :return: (next states, shape (N,); rewards ``R(s')`` of eq. (6), shape (N,)).
        """
        p = self.model.params
        states = np.asarray(states, dtype=np.int64)
        actions = np.asarray(actions, dtype=np.int64)
        ps, cp, goal_code, energy, cs, block, code, fault = (
            d.astype(np.int64) for d in unravel(states, self.model.shape))
        cp2 = self.model.dest_partition[cp, block, actions]
        block2 = self.model.dest_block[cp, block, actions]
        energy2 = np.maximum(energy - self.model.energy_cost[actions], 0)
        crossed = cp2 != cp
        code = np.where(crossed, self.model.entry_codes[cp2], code)
        ps = np.where(crossed, 0, ps)
        draws = rng.random((states.shape[0], 3 + self.model.q))
        status = self.model.status_at[block2, code].astype(np.int64)
        seen = np.where(draws[:, 0] < p.observe_probability,
                        np.where(draws[:, 1] < p.hazard_prior, _HAZARDOUS, _FRIENDLY), _UNKNOWN)
        status2 = np.where(status == _UNKNOWN, seen, status)
        code2 = code + (status2 - status) * self.model.pow3[block2]
        fault2 = fault | (draws[:, 2] < self.model.fault_by_status[status2])
        for k in range(self.model.q):
            chance = p.goal_probability * self.model.goal_likelihood[k, cp2, block2]
            hit = (draws[:, 3 + k] < chance).astype(np.int64)
            goal_code = goal_code | (hit << (self.model.q - 1 - k))
        ps2 = ps | self.model.all_known[code2]
        nxt = ravel(
            (ps2, cp2, goal_code, energy2, cs, block2, code2, fault2), self.model.shape)
        rewards = self.model.reward_of_digits(ps2, cp2, energy2, cs, block2, code2, fault2)
        return nxt.astype(np.int64), rewards.astype(np.float64)
