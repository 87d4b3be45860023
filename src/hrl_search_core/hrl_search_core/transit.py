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
the model's (j's status in the step). ``p_b`` is the chance of losing the robot in
block b as the leader knows it:

- known to burn: ``crossing_fire``, the chance a robot driving through a burning block
  is destroyed (the simulated world's 0.02 per step over a move's 8 s: 0.15);
- unknown: the share of the blocks reported so far that burn, ``(h + 1) / (n + 2)``
  (h of n reported blocks hazardous; Laplace's rule, so that it is defined before any
  report), times ``crossing_fire``;
- friendly: 0 (seen without fire; fire spreads at 0.01 per neighbour per step, and the
  way through takes seconds).

Why not the model's own ``p_fail_*`` per block (0.05 unknown, our reading of a block on
the way as one step of the model): the model's per-step chances are of its abstract
step, and per block they made travel about six times as risky as measured (large.yaml:
50 robots lost on the way in 1,176 orders, 4 %, against 19 % for a route of four
unknown blocks). The leader then put robots on standby instead of sending them where
the goals were, and lost more robots than before (``docs/results.md``, 2026-12-15).

The tables are not changed: they are solved or trained for the model without travel,
and later orders are valued without theirs. This is a one-step lookahead, as the goal
belief's (``leader_policy``): on the belief's row, ``Q_T = Q_m(s, a) - tau_ij (Q(s, a) -
Q(s with a_i = 0, a))``, the belief's plan less what the table says the loss would cost.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import math

from hrl_search_core.building import BlockId, Building, routes_into
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

CROSSING_FIRE = 1.0 - (1.0 - 0.02) ** 8
"""Chance a robot driving through a burning block is destroyed: the simulated world's
destruction of 0.02 per step (``world_model.DynamicsParams``) over a move's 8 s."""
_CACHE_LIMIT = 4096


class TransitRisk:
    """
    The chance of losing a robot on its way into each partition (module docstring).

    :param building: the building (its grid and doors; no truth is read).
    :param crossing_fire: chance a robot driving through a burning block is destroyed.
    :raises ValueError: if ``crossing_fire`` is not a probability.
    """

    def __init__(self, building: Building, crossing_fire: float = CROSSING_FIRE) -> None:
        """Keep the building and the chance of crossing fire."""
        if not 0.0 <= crossing_fire <= 1.0:
            raise ValueError(f'crossing_fire must be in [0, 1], got {crossing_fire!r}')
        self.building = building
        self.crossing_fire = crossing_fire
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
        return self.risks_of([start], status)[0]

    def risks_of(self, starts: Sequence[BlockId], status: Mapping[BlockId, BlockStatus]
                 ) -> list[NDArray[np.float64]]:
        """Return :meth:`risks` of robots in each of ``starts``, the status read once."""
        fire = frozenset(block for block, s in status.items() if s is BlockStatus.HAZARDOUS)
        reported = sum(s is not BlockStatus.UNKNOWN for s in status.values())
        unknown = self.crossing_fire * (len(fire) + 1) / (reported + 2)
        lost = {BlockStatus.UNKNOWN: unknown, BlockStatus.FRIENDLY: 0.0,
                BlockStatus.HAZARDOUS: self.crossing_fire}
        taus = []
        for start in starts:
            tau = np.zeros(self.building.n_partitions)
            for partition, on_way in self._routes(start, fire):
                tau[partition - 1] = 1.0 - math.prod(1.0 - lost[status[block]]
                                                     for block in on_way)
            taus.append(tau)
        return taus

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
