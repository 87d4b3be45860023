"""
The leader's decisions: its MDP state from the team, and the action its policy picks.

The leader node calls :meth:`LeaderPolicy.decide` every decision period. The state
``{A, B, C, G, Sb}`` is read off :class:`~hrl_search_core.team.Team`; the action is the
best one by the policy's Q-table among those that can be carried out (a failed robot
cannot be assigned, a robot already in a partition is not assigned to it again, and one
on standby is not put on standby again), so the policy never stalls on an impossible
order; NOOP is always possible. Nothing else is masked: which partition keeps a searcher
is the model's to say (the live team's model, :mod:`hrl_search_core.leader_extension`,
penalises an open goal whose likely partition has none). A robot the policy has just
ordered keeps that order for ``dwell_s`` of sim time: a Q-table learned from samples is
noisy, and where two assignments are nearly tied it would send a robot back and forth
every decision (seen on the larger building) before it could drive anywhere. The dwell
holds only while the team is as it was when the order was given: once a robot fails or
recovers (A) or a goal is achieved (G), every order may change at once (a lost searcher's
partition is not left empty for the rest of a dwell).
"""

from __future__ import annotations

import math

from hrl_search_core.leader import ActionKind, LeaderMDP, LeaderState
from hrl_search_core.mdp import greedy_actions
from hrl_search_core.team import Order, Team
from hrl_search_core.vocabulary import Reason, RobotMode
import numpy as np
from numpy.typing import NDArray


class LeaderPolicy:
    """
    A greedy policy over a leader Q-table.

    :param mdp: the leader MDP of the building (p robots, r partitions, q goals).
    :param q: Q, shape (S, A), e.g. from :func:`hrl_search_core.policy_cache.leader_q`.
    :param dwell_s: sim time a robot keeps a policy order before the policy may change it [s].
    :raises ValueError: if ``q`` does not fit the model or ``dwell_s`` is negative.
    """

    def __init__(self, mdp: LeaderMDP, q: NDArray[np.float64], dwell_s: float = 10.0) -> None:
        """Keep the model and its table."""
        if q.shape != (mdp.n_states, mdp.n_actions):
            raise ValueError(f'Q has shape {q.shape}, the model needs '
                             f'{(mdp.n_states, mdp.n_actions)}')
        if dwell_s < 0.0:
            raise ValueError(f'dwell_s must be >= 0, got {dwell_s}')
        self.mdp = mdp
        self.q = q
        self.dwell_s = dwell_s
        self._ordered_at: dict[str, tuple[float, tuple[int, ...], tuple[int, ...]]] = {}
        """Robot -> (sim time, A, G) of its last policy order."""

    def state(self, team: Team) -> LeaderState:
        """
        Return the leader MDP state of the team.

        A robot not heard from yet counts as working (the leader has no reason to think
        otherwise); ``sb_i = 0`` for a robot on standby, for a failure or by order.
        """
        robots = list(team.robots.values())
        return LeaderState(
            working=tuple(0 if r.failed else 1 for r in robots),
            partition_status=tuple(int(s) for s in team.partition_status),
            assigned=tuple(r.partition for r in robots),
            goals=tuple(int(g) for g in team.goal_achieved),
            standby=tuple(0 if r.mode is RobotMode.STANDBY else 1 for r in robots))

    def possible(self, team: Team, now_s: float) -> NDArray[np.bool_]:
        """Return which actions can be carried out at sim time ``now_s`` [s], shape (A,)."""
        r = self.mdp.n_partitions
        mask = np.zeros(self.mdp.n_actions, dtype=bool)
        mask[self.mdp.noop] = True
        state = self.state(team)
        for i, robot in enumerate(team.robots.values()):
            if robot.failed or robot.mode is RobotMode.UNKNOWN:
                continue
            if self._dwelling(robot.name, now_s, state):
                continue
            working = robot.mode is RobotMode.WORKING
            for j in range(r):
                mask[self.mdp.assign_actions[i, j]] = not working or robot.partition != j + 1
            mask[self.mdp.standby_actions[i]] = working
        return mask

    def _dwelling(self, name: str, now_s: float, state: LeaderState) -> bool:
        """Return True while ``name`` keeps its last policy order (dwell, same A and G)."""
        at, working, goals = self._ordered_at.get(name, (-math.inf, (), ()))
        return (now_s - at < self.dwell_s and working == state.working
                and goals == state.goals)

    def keep(self, team: Team, name: str, now_s: float) -> None:
        """
        Start ``name``'s dwell as if its current order had just been given.

        A restarted leader adopts each robot's order from its heartbeat; the order came from
        the policy of the leader before it, so the same dwell protects it from being undone
        at once: a restarted leader gives no order that contradicts its predecessor.

        :param now_s: sim time of the adoption [s].
        """
        state = self.state(team)
        self._ordered_at[name] = (now_s, state.working, state.goals)

    def decide(self, team: Team, now_s: float) -> tuple[int, list[Order]]:
        """
        Pick the best possible action for the team's state and carry it out on ``team``.

        Among tied actions (``mdp.TIE_RTOL``) the lowest index is taken.

        :param now_s: sim time of the decision [s].
        :return: (the action, 0-based; the orders it gives, none for NOOP).
        """
        state = self.state(team)
        values = np.where(self.possible(team, now_s), self.q[self.mdp.encode(state)], -np.inf)
        action = int(greedy_actions(values[np.newaxis, :])[0])
        kind, agent, partition = self.mdp.decode_action(action)
        names = list(team.robots)
        detail = f'policy action {self.mdp.action_name(action)}'
        if kind is ActionKind.ASSIGN:
            name = names[agent]
            team.assign(name, partition + 1)
            self._ordered_at[name] = (now_s, state.working, state.goals)
            return action, [Order(name, partition + 1, False, Reason.POLICY, detail)]
        if kind is ActionKind.STANDBY:
            name = names[agent]
            self._ordered_at[name] = (now_s, state.working, state.goals)
            return action, [team.stand_by(name, detail)]
        return action, []
