"""
The member MDP as the solvers and learners use it: the model, its kernel and its sampler.

:class:`MemberMDP` is a :class:`~hrl_search_core.member.model.MemberModel` that also
backs up (:class:`~hrl_search_core.member.kernel.MemberKernel`) and samples
(:class:`~hrl_search_core.member.sampler.MemberSampler`); it satisfies
:class:`~hrl_search_core.mdp.MDPModel`, :class:`~hrl_search_core.mdp.GreedyBackup` and
:class:`~hrl_search_core.mdp.SplitValueBackup`.
"""

from __future__ import annotations

from hrl_search_core.building import Building
from hrl_search_core.member.kernel import MemberKernel
from hrl_search_core.member.model import MemberModel, MemberParams
from hrl_search_core.member.sampler import MemberSampler
import numpy as np
from numpy.typing import NDArray


class MemberMDP(MemberModel):
    """The member model of section 3.2 (see :class:`MemberModel`) with its backups and sampler."""

    def __init__(self, building: Building, params: MemberParams | None = None) -> None:
        """
        Build the model for one building, its kernel and its sampler.

        :param building: the checked building (partitions, blocks, doors, survivors).
        :param params: weights and probabilities; ``None`` takes the defaults.
        :raises ValueError: as :class:`MemberModel`.
        """
        super().__init__(building, params)
        self.kernel = MemberKernel(self)
        """The backups (:mod:`hrl_search_core.member.kernel`)."""
        self.sampler = MemberSampler(self)
        """The batch sampler (:mod:`hrl_search_core.member.sampler`)."""

    def q_backup(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """Return Q, shape (S, 5); see :meth:`MemberKernel.q_backup`."""
        return self.kernel.q_backup(values, gamma)

    def greedy_backup(self, values: NDArray[np.float64], gamma: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return ``(max_a Q, greedy action)``; see :meth:`MemberKernel.greedy_backup`."""
        return self.kernel.greedy_backup(values, gamma)

    def split_value_backup(self, values: NDArray[np.float64], gamma: float,
                           out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Return the split backup; see :meth:`MemberKernel.split_value_backup`."""
        return self.kernel.split_value_backup(values, gamma, out)

    def stay_probabilities(self) -> NDArray[np.float64]:
        """Return P(nothing moves) per post-move state, see :class:`MemberKernel`."""
        return self.kernel.stay_probabilities()

    def sample_step(self, states: NDArray[np.int64], actions: NDArray[np.int64],
                    rng: np.random.Generator) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Sample one transition per pair; see :meth:`MemberSampler.sample_step`."""
        return self.sampler.sample_step(states, actions, rng)
