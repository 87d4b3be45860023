"""
The frontier leader: the ``greedy`` baseline's leader, and the leader node's ``policy:=greedy``.

While goals are open, it spreads the working robots over the partitions that have blocks
no report has classified yet (all partitions once every block has a report): at most one
reassignment per decision, a robot from a partition outside that set, else from the
busiest partition to the idlest when they differ by two or more, to the idlest (ties to
the lowest partition). A robot keeps an order for the dwell.

It reads only the team's picture (:class:`~hrl_search_core.team.Team`), no model, so it
leads a team of any size: the planned and learned leaders
(:mod:`~hrl_search_core.leader_policy`) refuse a team whose leader MDP is too large
(:class:`~hrl_search_core.leader.LeaderModelTooLarge`). Its orders come from the policy
(``Reason.POLICY``); the rules (heartbeat loss, fault, low fuel) stay the team's.
"""

from __future__ import annotations

import math

from hrl_search_core.building import Building
from hrl_search_core.team import Order, Team
from hrl_search_core.vocabulary import BlockStatus, Reason, RobotMode


class GreedyLeader:
    """The frontier leader of the module docstring."""

    def __init__(self, building: Building, dwell_s: float) -> None:
        """
        Keep the building's sizes; no robot has been ordered yet.

        :param dwell_s: how long a robot keeps an order before it may get another [s, sim
            time] (the leader node's ``policy_dwell``).
        """
        self.building = building
        self.dwell_s = dwell_s
        self._ordered_at: dict[str, float] = {}

    def keep(self, team: Team, name: str, now_s: float) -> None:
        """
        Start ``name``'s dwell as if its current order had just been given.

        As :meth:`~hrl_search_core.leader_policy.LeaderPolicy.keep`: a restarted leader
        adopts each robot's order from its heartbeat and does not undo it at once.
        """
        self._ordered_at[name] = now_s

    def decide(self, team: Team, now_s: float) -> tuple[int, list[Order]]:
        """
        Reassign at most one working robot and carry it out on ``team``.

        :return: (the order's action in the leader MDP's numbering, 0-based: robot ``i``
            to partition ``j`` is ``i * r + j - 1``, none is ``p * r + p``; the orders).
        """
        p, r = len(self.building.robots), self.building.n_partitions
        noop = p * r + p
        if all(team.goal_achieved):
            return noop, []
        open_partitions = sorted({b[0] for b, s in team.block_status.items()
                                  if s is BlockStatus.UNKNOWN}) or list(range(1, r + 1))
        working = [robot for robot in team.robots.values()
                   if not robot.failed and robot.mode is RobotMode.WORKING]
        load = {j: sum(robot.partition == j for robot in working) for j in range(1, r + 1)}
        idlest = min(open_partitions, key=lambda j: (load[j], j))
        movable = [robot for robot in working
                   if now_s - self._ordered_at.get(robot.name, -math.inf) >= self.dwell_s]
        outside = [robot for robot in movable if robot.partition not in open_partitions]
        busiest = max(open_partitions, key=lambda j: (load[j], -j))
        crowded = [robot for robot in movable if robot.partition == busiest]
        if outside:
            robot = outside[0]
        elif crowded and load[busiest] - load[idlest] >= 2:
            robot = crowded[0]
        else:
            return noop, []
        team.assign(robot.name, idlest)
        self._ordered_at[robot.name] = now_s
        index = list(team.robots).index(robot.name)
        return index * r + idlest - 1, [Order(robot.name, idlest, False, Reason.POLICY,
                                              f'greedy: partition {idlest} least covered')]
