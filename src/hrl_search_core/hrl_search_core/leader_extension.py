"""
The live team's leader model: the paper's leader MDP plus one named reward term, goal cover.

The paper's reward (3) pays for achieved goals and working agents and penalises
standby, crowding, hostile crowding and unknown partitions; nothing in it asks that an
open goal's likely partition keeps a searcher. Under the paper's model the leader may
leave such a partition empty (every robot in one partition, or the last searcher on
standby), which the old leader patched with hand rules (keep the last working robot of
a partition, give an orphaned partition a robot from one with two). Here the model says
it instead, and the policy decides:

*Goal cover* (our extension of eq. 3, weight ``lambda_goal_cover``)::

    R'(s) = R(s) - lambda_7 (e^{n(s)} - 1),
    n(s) = sum_k (1 - g_k) [no active working agent is assigned to goal k's likely partition]

"Keep a searcher where open goals are likely", and, since a failed robot (``a_i = 0``)
and a standby one (``sb_i = 0``) search nothing, "a lost robot's partition needs a
searcher" when an open goal is likely there. ``e^n - 1`` is 0 when every open goal is
covered, in the exponential form of the paper's other terms. The transitions are the
paper's Fig. 2 unchanged; the paper tables (``scripts/paper_tables.sh``) keep the
paper's own :class:`~hrl_search_core.leader.LeaderMDP`.

The weight: an uncovered goal costs ``lambda_7 (e - 1)`` per step, which must outweigh
what the paper's terms gain by keeping every robot out of a hostile partition
(``lambda_2 e^{sum a}`` for the risk ``p_fail_hostile``, and the standby penalty): 20
makes the trained policy send a searcher to every open goal's partition in the states
the old rules forced, checked in ``test_leader_extension.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from hrl_search_core.building import Building
from hrl_search_core.leader import LeaderMDP, LeaderParams
import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class TeamLeaderParams(LeaderParams):
    """:class:`LeaderParams` plus the goal-cover weight of the live team's reward."""

    lambda_goal_cover: float = 20.0
    """lambda_7: weight of the penalty e^{open goals without a searcher} - 1 (ours)."""

    def __post_init__(self) -> None:
        """
        Check the paper's fields and the goal-cover weight.

        :raises ValueError: if a weight is negative or not finite, or a probability is
            outside [0, 1].
        """
        super().__post_init__()
        if not math.isfinite(self.lambda_goal_cover) or self.lambda_goal_cover < 0.0:
            raise ValueError('lambda_goal_cover must be a finite weight >= 0, got '
                             f'{self.lambda_goal_cover!r}')


class TeamLeaderMDP(LeaderMDP):
    """
    The leader MDP of section 3.1 with the goal-cover term in its reward (module docstring).

    Everything else (states, actions, Fig. 2's factors, the solvers and learners) is the
    paper's model; :attr:`params` is a :class:`TeamLeaderParams`, so the policy cache's key
    (which includes the parameters) tells this model's tables from the paper's.
    """

    params: TeamLeaderParams

    def __init__(self, n_agents: int, n_partitions: int, n_goals: int,
                 params: LeaderParams | None = None) -> None:
        """
        Build the model; ``params`` defaults to ``TeamLeaderParams()``.

        :raises TypeError: if ``params`` is a plain :class:`LeaderParams`.
        """
        params = params if params is not None else TeamLeaderParams()
        if not isinstance(params, TeamLeaderParams):
            raise TypeError('TeamLeaderMDP needs TeamLeaderParams (the paper model is '
                            'LeaderMDP)')
        super().__init__(n_agents, n_partitions, n_goals, params)

    def uncovered_goals(self, a: NDArray[np.int64], sb: NDArray[np.int64],
                        c: NDArray[np.int64], g: NDArray[np.int64]) -> NDArray[np.int64]:
        """
        Return n(s): open goals whose likely partition has no active working agent.

        :param a: A digits, shape (p, ...).
        :param sb: Sb digits, shape (p, ...).
        :param c: C digits, 0-based partitions, shape (p, ...).
        :param g: G digits, shape (q, ...).
        :return: shape (...), the count.
        """
        searching = a * sb
        total = np.zeros(np.broadcast_shapes(a.shape[1:], g.shape[1:]), dtype=np.int64)
        for k, j in enumerate(self.goal_partitions):
            covered = (searching * (c == j)).max(axis=0)
            total = total + (1 - g[k]) * (1 - covered)
        return total

    def _reward_table(self) -> NDArray[np.float64]:
        """R'(s): the paper's eq. (3) table minus the goal-cover penalty."""
        table = super()._reward_table()
        weight = self.params.lambda_goal_cover
        if weight == 0.0 or self.n_goals == 0:
            return table
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        ctx = np.indices((2,) * p + (2,) * p + (r,) * p + (2,) * q)
        n = self.uncovered_goals(ctx[:p], ctx[p:2 * p], ctx[2 * p:3 * p], ctx[3 * p:])
        penalty = self.placed(weight * (np.exp(n) - 1.0),
                              self.a_axes + self.sb_axes + self.c_axes + self.g_axes)
        return (table.reshape(self.shape) - penalty).reshape(-1)


def team_leader_mdp(building: Building, params: TeamLeaderParams | None = None
                    ) -> TeamLeaderMDP:
    """
    Return the live team's leader model of a building (what the leader node and demo load).

    :param building: a checked building; only what the team may know is read.
    :param params: defaults to ``TeamLeaderParams()``.
    """
    mdp = TeamLeaderMDP.for_building(building, params or TeamLeaderParams())
    assert isinstance(mdp, TeamLeaderMDP)
    return mdp
