"""
Travel (ours): the chance that a robot sent to another partition is lost on its way there.

The leader model of section 3.1 moves an assigned robot into its new partition in one
step, with that partition's failure chance (Fig. 2). In the building the robot drives
there a block at a time (8 s a move), through blocks of its own partition and of others,
some unknown, some perhaps burning. With the fire drawn per seed on ``wards.yaml``, 30 of
the planned team's 118 robots lost were on the way to a partition the leader had sent
them to, 11 of them through fire their member knew of (the only door, burning), while
the frontier baseline, whose leader rarely reassigns, lost none so (``docs/results.md``).

At each decision the leader values an order that sends robot i into partition j as

    Q_T(s, a) = (1 - tau_ij) Q(s, a) + tau_ij Q(s with a_i = 0, a),

the robot lost on the way with chance ``tau_ij`` before the model's step (which then
runs without it). ``tau_ij = 1 - prod_b (1 - p_b)`` over the blocks b of the route the
member will drive (:func:`~hrl_search_core.building.route_into`: the shortest way into j,
round known fire where there is another way) before j's first block, whose own risk is
the model's (j's status in the step). Each block on the way counts as a step of the
model in a partition of that block's status as the leader knows it: ``p_fail_unknown``,
``p_fail_friendly``, and for a block known to burn the paper's ``p_fail_hostile`` (0.2):
the team model's 0.05 (``leader_extension``, "Hostile") is for a partition with fire
somewhere in it, not for driving through the fire.

The tables are not changed: they are solved or trained for the model without travel,
and later orders are valued without theirs. This is a one-step lookahead, as the goal
belief's (``leader_policy``): on the belief's row, ``Q_T = Q_m(s, a) - tau_ij (Q(s, a) -
Q(s with a_i = 0, a))``, the belief's plan less what the table says the loss would cost.
"""

from __future__ import annotations

from collections.abc import Mapping
import math

from hrl_search_core.building import BlockId, Building, routes_into
from hrl_search_core.leader import LeaderParams
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

_CACHE_LIMIT = 4096


class TransitRisk:
    """
    The chance of losing a robot on its way into each partition (module docstring).

    :param building: the building (its grid and doors; no truth is read).
    :param params: the leader model's parameters, for ``p_fail_unknown`` and
        ``p_fail_friendly``; a block known to burn counts with the paper's
        ``p_fail_hostile`` (:class:`~hrl_search_core.leader.LeaderParams`' default).
    """

    def __init__(self, building: Building, params: LeaderParams) -> None:
        """Keep the building and the per-block failure chance of each status."""
        self.building = building
        self.p_fail = (params.p_fail_unknown, params.p_fail_friendly,
                       LeaderParams().p_fail_hostile)
        """Failure chance of one block on the way, by :class:`BlockStatus` value."""
        self._cache: dict[tuple[BlockId, frozenset[BlockId]],
                          tuple[tuple[int, tuple[BlockId, ...]], ...]] = {}

    def risks(self, start: BlockId, status: Mapping[BlockId, BlockStatus]
              ) -> NDArray[np.float64]:
        """
        Return tau_j of a robot in ``start`` for each partition j (index 0 = partition 1).

        0 for ``start``'s own partition and for a partition no route reaches (an order
        there is no travel the model could value).

        :param start: the robot's block.
        :param status: the leader's status of every block of the building.
        :return: shape (r,).
        """
        fire = frozenset(block for block, s in status.items() if s is BlockStatus.HAZARDOUS)
        tau = np.zeros(self.building.n_partitions)
        for partition, on_way in self._routes(start, fire):
            tau[partition - 1] = 1.0 - math.prod(1.0 - self.p_fail[status[block]]
                                                 for block in on_way)
        return tau

    def _routes(self, start: BlockId, fire: frozenset[BlockId]
                ) -> tuple[tuple[int, tuple[BlockId, ...]], ...]:
        """Return (partition, the blocks on the way there) of each route (cached: the search)."""
        key = (start, fire)
        routes = self._cache.get(key)
        if routes is None:
            routes = tuple((partition, path[:-1]) for partition, (_, path)
                           in routes_into(self.building, start, fire).items())
            if len(self._cache) >= _CACHE_LIMIT:
                self._cache.clear()
            self._cache[key] = routes
        return routes
