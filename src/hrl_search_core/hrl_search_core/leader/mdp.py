"""
The leader MDP as the solvers and learners use it: the model, its kernel and its sampler.

:class:`LeaderMDP` is a :class:`~hrl_search_core.leader.model.LeaderModel` that also
backs up (:class:`~hrl_search_core.leader.kernel.LeaderKernel`) and samples
(:class:`~hrl_search_core.leader.sampler.LeaderSampler`); it satisfies
:class:`~hrl_search_core.mdp.MDPModel` and every optional backup protocol of
:mod:`hrl_search_core.mdp`.
"""

from __future__ import annotations

from typing import Self, TYPE_CHECKING

from hrl_search_core.leader.kernel import LeaderKernel
from hrl_search_core.leader.model import check_leader_size, LeaderModel, LeaderParams
from hrl_search_core.leader.sampler import LeaderSampler
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.building import Building


class LeaderMDP(LeaderModel):
    """The leader model of section 3.1 (see :class:`LeaderModel`) with its backups and sampler."""

    def __init__(self, n_agents: int, n_partitions: int, n_goals: int,
                 params: LeaderParams | None = None) -> None:
        """
        Build the model, its kernel and its sampler.

        :param n_agents: p >= 1.
        :param n_partitions: r >= 1.
        :param n_goals: q >= 0.
        :param params: weights and probabilities; defaults to ``LeaderParams()``.
        :raises ValueError: as :class:`LeaderModel`.
        :raises LeaderModelTooLarge: above ``MAX_LEADER_STATES``, before allocating.
        """
        check_leader_size(n_agents, n_partitions, n_goals)
        super().__init__(n_agents, n_partitions, n_goals, params)
        self.kernel = LeaderKernel(self)
        """The backups (:mod:`hrl_search_core.leader.kernel`)."""
        self.sampler = LeaderSampler(self)
        """The batch sampler (:mod:`hrl_search_core.leader.sampler`)."""

    @classmethod
    def for_building(cls, building: Building, params: LeaderParams | None = None) -> Self:
        """
        Build the model of a building (:meth:`LeaderModel.for_building`) with its tables.

        :raises LeaderModelTooLarge: naming the building, before allocating anything.
        """
        check_leader_size(len(building.robots), building.n_partitions, building.n_goals,
                          f'building {building.name!r}')
        return super().for_building(building, params)

    @property
    def n_factor_entries(self) -> int:
        """Entries of the stored factor tables the backup uses (what stands in for T)."""
        return self.kernel.n_factor_entries

    def q_backup(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """Return Q, shape (S, A); see :meth:`LeaderKernel.q_backup`."""
        return self.kernel.q_backup(values, gamma)

    def greedy_backup(self, values: NDArray[np.float64], gamma: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return ``(max_a Q, greedy action)``; see :meth:`LeaderKernel.greedy_backup`."""
        return self.kernel.greedy_backup(values, gamma)

    def value_backup(self, values: NDArray[np.float64], gamma: float,
                     out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Return ``max_a Q``; see :meth:`LeaderKernel.value_backup`."""
        return self.kernel.value_backup(values, gamma, out)

    def split_value_backup(self, values: NDArray[np.float64], gamma: float,
                           out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Return the split backup; see :meth:`LeaderKernel.split_value_backup`."""
        return self.kernel.split_value_backup(values, gamma, out)

    def stay_probabilities(self) -> NDArray[np.float64]:
        """Return ``P(s' = x | x)`` per post-action state, see :class:`LeaderKernel`."""
        return self.kernel.stay_probabilities()

    def expect(self, next_values: NDArray[np.float64], support: bool = False
               ) -> NDArray[np.float64]:
        """Return U = E[W(s') | x] per post-action state; see :meth:`LeaderKernel.expect`."""
        return self.kernel.expect(next_values, support)

    def n_transitions(self) -> int:
        """Count the (s, a, s') with T > 0; see :meth:`LeaderKernel.n_transitions`."""
        return self.kernel.n_transitions()

    def sample_step(self, states: NDArray[np.int64], actions: NDArray[np.int64],
                    rng: np.random.Generator) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Sample one transition per pair; see :meth:`LeaderSampler.sample_step`."""
        return self.sampler.sample_step(states, actions, rng)
