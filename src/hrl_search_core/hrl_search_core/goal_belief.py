"""
The leader's belief over where the open goals are, from the blocks its team has searched.

The leader MDP's state {A, B, C, G, Sb} of eq. (1) says which goals are achieved, not where
the open ones may still be: a partition searched without a find keeps its prior mass, so
a planned leader keeps a robot in a partition it has searched empty (with uniform priors
the cover term and the goal chances are the same wherever the robot is, and a partition
seen friendly is safer than an unknown one). The belief is what the leader learns from
its reports (our extension, ``docs/team.md``): per open goal k, the posterior of its
survivor's block,

    P(k in b | reports) ~ prior_k(b) * L(b),
    L(b) = 0 if a survivor was found in b (one survivor per block), else
           miss if b was reported (a frame classified at or above ``min_confidence``)
           without a survivor, else 1,

and its partition masses ``m_kj = sum_{b in j} P(k in b | reports)``, which the live
leader model plans on (:meth:`~hrl_search_core.leader_extension.TeamLeaderMDP.belief_q`).
``miss`` is the classifier's rate of confident frames that miss a survivor in view,
measured on rendered frames (``SensorModel.survivor_miss_rate``, what the leader node and
the benchmark pass). A block counts once, however many frames of it were classified:
frames of one visit are not independent looks (the same view, the same light).
Survivors do not move, so a searched block's evidence does not age (the members' block
knowledge does: fire spreads). If every block of a goal's prior is ruled out (the
reports contradict the prior: more survivors found than it allows), the belief falls
back to the prior rather than divide by zero.
"""

from __future__ import annotations

from hrl_search_core.building import Building
from hrl_search_core.team import Team
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray


class GoalBelief:
    """
    Posterior partition masses of the open goals of one building (module docstring).

    :param building: the building (its goal priors; never its true survivors).
    :param miss_rate: P(a confident frame misses a survivor in view) in [0, 1).
    :raises ValueError: if ``miss_rate`` is outside [0, 1).
    """

    def __init__(self, building: Building, miss_rate: float) -> None:
        """Keep the priors per block and each block's partition."""
        if not 0.0 <= miss_rate < 1.0:
            raise ValueError(f'miss_rate must be in [0, 1), got {miss_rate!r}')
        self.building = building
        self.miss_rate = miss_rate
        blocks = building.blocks
        self._blocks = blocks
        self._prior = np.array(building.goal_priors, dtype=np.float64).reshape(
            building.n_goals, len(blocks))
        self._in_partition = np.zeros((len(blocks), building.n_partitions))
        self._in_partition[np.arange(len(blocks)), [b[0] - 1 for b in blocks]] = 1.0

    def block_likelihood(self, team: Team) -> NDArray[np.float64]:
        """Return L(b) of the module docstring for every block, in ``building.blocks`` order."""
        found = set(team.survivors_seen)
        return np.array([0.0 if block in found
                         else self.miss_rate if team.block_status[block] is not BlockStatus.UNKNOWN
                         else 1.0 for block in self._blocks])

    def partition_masses(self, team: Team) -> NDArray[np.float64]:
        """
        Return m[k, j], P(open goal k's survivor is in partition j | reports), shape (q, r).

        Rows of achieved goals are their priors (the model counts only open goals).

        :param team: the leader's team (its block reports and finds).
        """
        post = self._prior * self.block_likelihood(team)
        total = post.sum(axis=1, keepdims=True)
        post = np.where(total > 0.0, post / np.where(total > 0.0, total, 1.0), self._prior)
        achieved = np.array(team.goal_achieved, dtype=bool)
        post[achieved] = self._prior[achieved]
        return post @ self._in_partition
