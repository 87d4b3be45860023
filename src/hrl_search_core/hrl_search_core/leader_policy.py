"""
The leader's decisions: its MDP state from the team, and the action its policy picks.

The leader node calls :meth:`LeaderPolicy.decide` every decision period. The state
``{A, B, C, G, Sb}`` is read off :class:`~hrl_search_core.team.Team`; the action is the
best one by the policy's Q-table among those that can be carried out (a failed robot
cannot be assigned, a robot already in a partition is not assigned to it again, and one
on standby is not put on standby again), so the policy never stalls on an impossible
order; NOOP is always possible. Nothing else is masked: which partition keeps a searcher
is the model's to say (the live team's model, :mod:`hrl_search_core.leader_extension`,
penalises an open goal whose likely partition has none).

Planning on the belief (the live team's extension): the table is the plan for the goal
priors, but the leader also learns where the open goals are not
(:class:`~hrl_search_core.goal_belief.GoalBelief`: a partition searched without a find
gives its mass to the others). Once the belief's partition masses differ from the
prior's, the row the decision reads is one backup of the table's values under the
belief's masses (:meth:`~hrl_search_core.leader_extension.TeamLeaderModel.belief_q`): the
model with the goals where they may still be, for this step, and the table's value
beyond it (a one-step lookahead on the belief; the standard errors of a learned table's
values carry through it). Where the masses are the prior's the table's own row is
that plan (for a solved table, the same numbers), so on buildings whose priors put each
goal in one partition (the paper's, ``large.yaml``) nothing changes. A robot the policy has just
ordered keeps that order for ``dwell_s`` of sim time: a Q-table learned from samples is
noisy, and where two assignments are nearly tied it would send a robot back and forth
every decision (seen on the larger building) before it could drive anywhere. The dwell
holds only while the team is as it was when the order was given: once a robot fails or
recovers (A) or a goal is achieved (G), every order may change at once (a lost searcher's
partition is not left empty for the rest of a dwell).

Ties go to NOOP: an order is given only when it is better than giving none by more than
``switch_rtol`` (relative). The leader model has no cost of reassigning (an assigned
agent is in its new partition at the next step), while in the building a reassigned
robot spends 8 s a block driving there, through doors and blocks it does not know, and
searches nothing meanwhile. With robots alike, swapping two of them is worth exactly
nothing in the model; taking the lowest tied index instead (an assignment, as NOOP is
the last action) sent robots back and forth across the larger building in the first
seconds (``docs/results.md``).

Travel (the live team's extension, ``transit``): the model's step puts an assigned robot
in its partition at once, so an order that sends one across the building through
unknown blocks or fire is valued as if the way there were safe. With a
:class:`~hrl_search_core.transit.TransitRisk`, each such order's value is mixed with the
table's value of the team without that robot, by the chance of losing it on its route
(:mod:`hrl_search_core.transit`), after the belief's backup and before the choice.

A learned table's noise (issue 10): the eq. (8) leader is trained on the model's own
samples from the value-iteration Q, bootstrapping on the solution's V, so its limit is
that Q and every difference from it is noise of the training (a constant rate keeps it);
where the model ties an order with NOOP the noise alone decided, and on the paper
building it swapped two robots across the door in the first seconds of every mission.
Given the table's standard errors (``q_stderr``, measured by the training itself,
``policy_cache.leader_q_stderr``), an order is given only when its learned advantage over
NOOP exceeds ``SIGNIFICANCE_Z`` standard errors of that difference.
"""

from __future__ import annotations

import copy
import math
from typing import TYPE_CHECKING

from hrl_search_core.leader import ActionKind, LeaderState, LumpedLeaderMDP
from hrl_search_core.leader.model import LeaderModel
from hrl_search_core.leader_extension import BeliefBasis, TeamLeaderMDP, TeamLeaderModel
from hrl_search_core.mdp import greedy_actions, TIE_RTOL
from hrl_search_core.solvers import DEFAULT_GAMMA
from hrl_search_core.team import Order, Team
from hrl_search_core.vocabulary import Reason, RobotMode
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.goal_belief import GoalBelief
    from hrl_search_core.transit import TransitRisk

Rows = tuple[NDArray[np.float64] | None, NDArray[np.float64] | None,
             NDArray[np.float64] | None]
"""A decision's rows: Q, its standard errors (or None), the reference (or None)."""
SIGNIFICANCE_Z = 1.96
"""Standard errors an order's learned advantage over NOOP must exceed (two-sided 95%, the
benchmark's intervals)."""
ROWS_CACHED = 4096
"""States whose table rows a policy keeps (shared by its fresh copies: the same tables)."""
BASES_CACHED = 1024
"""States whose belief basis a policy keeps (likewise; each is some kB)."""
BELIEF_ATOL = 1e-9
"""Partition masses within this of the prior's are the prior's (the table's own plan)."""


class LeaderPolicy:
    """
    A greedy policy over a leader Q-table.

    :param mdp: the leader MDP of the building (p robots, r partitions, q goals), full or
        lumped (robots alike; its rows are read in the team's agent numbering); a model
        without tables serves a table that ignores the state (``random``).
    :param q: Q, shape (S, A), e.g. from :func:`hrl_search_core.policy_cache.leader_q`.
    :param dwell_s: sim time a robot keeps a policy order before the policy may change it [s].
    :param switch_rtol: an order must beat NOOP by more than ``switch_rtol * max(1, |Q|)``
        (module docstring); the default counts only rounding as a tie.
    :param q_stderr: standard errors of ``q``'s entries, shape (S, A), for a learned table
        (module docstring); None (an exact table) takes ``q`` as it is.
    :param reference: with ``q_stderr``, the exact table the learned one started from
        (the MDP's Q): its choice stands unless the learned table beats it significantly;
        None: NOOP stands so.
    :param belief: the leader's belief over where the open goals are, planned on once it
        departs from the prior (module docstring; ``mdp`` must be a
        :class:`~hrl_search_core.leader_extension.TeamLeaderModel`'s); None: the table alone.
    :param gamma: the discount the tables were solved or trained with (for ``belief``).
    :param transit: the chance of losing a robot on its way into each partition, which
        the orders that move one are valued with (:mod:`hrl_search_core.transit`); None:
        the model's own value (an assigned robot is in its partition at the next step).
    :raises ValueError: if ``q`` or ``q_stderr`` does not fit the model, or ``dwell_s`` or
        ``switch_rtol`` is negative.
    :raises TypeError: for a belief over a model without goal masses.
    """

    def __init__(self, mdp: LeaderModel | LumpedLeaderMDP, q: NDArray[np.float64],
                 dwell_s: float = 10.0,
                 switch_rtol: float = TIE_RTOL,
                 q_stderr: NDArray[np.float64] | None = None,
                 reference: NDArray[np.float64] | None = None,
                 belief: GoalBelief | None = None, gamma: float = DEFAULT_GAMMA,
                 transit: TransitRisk | None = None) -> None:
        """Keep the model and its table."""
        for name, table in (('Q', q), ('q_stderr', q_stderr), ('reference', reference)):
            if table is not None and table.shape != (mdp.n_states, mdp.n_actions):
                raise ValueError(f'{name} has shape {table.shape}, the model needs '
                                 f'{(mdp.n_states, mdp.n_actions)}')
        if dwell_s < 0.0:
            raise ValueError(f'dwell_s must be >= 0, got {dwell_s}')
        if not switch_rtol >= 0.0:
            raise ValueError(f'switch_rtol must be >= 0, got {switch_rtol}')
        if belief is not None and not _plans_on_beliefs(mdp):
            raise TypeError('planning on a goal belief needs the TeamLeaderModel (goal masses)')
        self.mdp = mdp
        self.q = q
        self.dwell_s = dwell_s
        self.switch_rtol = switch_rtol
        self.q_stderr = q_stderr
        self.reference = reference
        self.belief = belief
        self.gamma = gamma
        self.transit = transit
        self._starts = None if transit is None else [
            robot.start for robot in transit.building.robots]
        self._values = None if belief is None else self._table_values()
        self._ordered_at: dict[str, tuple[float, tuple[int, ...], tuple[int, ...]]] = {}
        """Robot -> (sim time, A, G) of its last policy order."""
        self._rows: dict[LeaderState, Rows] = {}
        """The tables' rows of states read lately (a state and its travel's recur)."""
        self._bases: dict[LeaderState, BeliefBasis] = {}
        """The belief backup's part of states read lately (new reports change the masses
        far more often than the state)."""
        self._last_belief: tuple[LeaderState, NDArray[np.float64], Rows] | None = None
        """The last decision's state, masses and rows on the belief."""

    def fresh(self) -> LeaderPolicy:
        """Return a policy on the same tables and settings that has given no order yet."""
        policy = copy.copy(self)  # the tables and their values are shared, not copied
        policy._ordered_at = {}
        return policy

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

    def possible(self, team: Team, now_s: float, state: LeaderState | None = None
                 ) -> NDArray[np.bool_]:
        """
        Return which actions can be carried out at sim time ``now_s`` [s], shape (A,).

        :param state: the team's state (:meth:`state`), if the caller has it.
        """
        r = self.mdp.n_partitions
        mask = np.zeros(self.mdp.n_actions, dtype=bool)
        mask[self.mdp.noop] = True
        state = self.state(team) if state is None else state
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

        NOOP when no possible order beats it by more than ``switch_rtol`` (and, for a
        learned table, by more than ``SIGNIFICANCE_Z`` standard errors); else the best such
        action, the lowest index among tied ones (``mdp.TIE_RTOL``).

        :param now_s: sim time of the decision [s].
        :return: (the action, 0-based; the orders it gives, none for NOOP).
        """
        state = self.state(team)
        possible = self.possible(team, now_s, state)
        q_row, q_stderr, reference, on_belief = self.rows(team, state, possible)
        if q_stderr is None:
            action = self._choice(q_row, possible)
        else:
            action = self._tested_choice(q_row, q_stderr, reference, possible)
        kind, agent, partition = self.mdp.decode_action(action)
        names = list(team.robots)
        detail = (f'policy action {self.mdp.action_name(action)}'
                  f'{" on the goal belief" if on_belief else ""}')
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

    def _choice(self, q_row: NDArray[np.float64], possible: NDArray[np.bool_]) -> int:
        """Return the best possible action of a row; NOOP unless an order beats it (rtol)."""
        noop = self.mdp.noop
        values = np.where(possible, q_row, -np.inf)
        action = int(greedy_actions(values[np.newaxis, :])[0])
        stay = values[noop]
        if values[action] - stay <= self.switch_rtol * max(1.0, abs(stay)):
            return noop
        return action

    def rows(self, team: Team, state: LeaderState,
             possible: NDArray[np.bool_] | None = None
             ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None,
                        NDArray[np.float64] | None, bool]:
        """
        Return the rows a decision in ``state`` reads: Q, its standard errors, the reference.

        The table's rows, or, once the belief's masses depart from the prior's, their
        backups under the belief (module docstring); with ``transit``, each order that
        sends a robot into another partition valued with the chance of losing it on the
        way (:mod:`hrl_search_core.transit`).

        :param possible: the actions that can be carried out (:meth:`possible`): the
            travel of a robot none of whose orders can be given is not valued; None: all.
        :return: (Q, standard errors or None, reference or None, True if on the belief).
        """
        at_state = self._table_rows(state)
        rows, on_belief = at_state, False
        if self.belief is not None:
            mass = self.belief.partition_masses(team)
            assert self._values is not None
            if np.abs(mass - self._values[2]).max(initial=0.0) > BELIEF_ATOL:
                rows, on_belief = self._belief_rows(state, mass), True
        if self.transit is not None:
            rows = self._on_the_way(team, state, rows, at_state, possible)
        q_row, q_stderr, reference = rows
        assert q_row is not None
        return q_row, q_stderr, reference, on_belief

    def _belief_rows(self, state: LeaderState, mass: NDArray[np.float64]) -> Rows:
        """Return the rows of the backup under ``mass`` at ``state`` (module docstring)."""
        last = self._last_belief
        if last is not None and last[0] == state and np.array_equal(last[1], mass):
            return last[2]  # most decisions come between reports: the same state and masses
        assert self._values is not None
        assert isinstance(self.mdp, TeamLeaderMDP | LumpedLeaderMDP)
        next_values, next_stderr, _ = self._values
        basis = self._bases.get(state)
        if basis is None:
            if len(self._bases) >= BASES_CACHED:
                self._bases.clear()
            basis = self.mdp.belief_basis(state, next_values, next_stderr)
            self._bases[state] = basis
        planned, planned_stderr = self.mdp.belief_backup(basis, mass)
        for table in (planned, planned_stderr):
            if table is not None:
                table.flags.writeable = False  # kept for the next decision
        rows = (planned[:, 0], planned_stderr, None if self.reference is None else planned[:, 1])
        self._last_belief = (state, mass, rows)
        return rows

    def _on_the_way(self, team: Team, state: LeaderState, rows: Rows, at_state: Rows,
                    possible: NDArray[np.bool_] | None) -> Rows:
        """
        Return ``rows`` with each order that moves a robot valued with its travel risk.

        ``Q_T = Q - tau (Q_table(s) - Q_table(s with a_i = 0))`` on each of robot i's
        assignments (:mod:`hrl_search_core.transit`; on the table's own row, the mixture
        ``(1 - tau) Q(s) + tau Q(s with a_i = 0)``), and likewise for the reference;
        standard errors combine as independent, ``sqrt(((1 - tau) se)^2 + (tau se_lost)^2)``.
        """
        assert self.transit is not None and self._starts is not None
        q_row, q_stderr, reference = (None if r is None else np.array(r, dtype=np.float64)
                                      for r in rows)
        assert q_row is not None
        working, starts = [], []
        for i, robot in enumerate(team.robots.values()):
            if not robot.failed:
                working.append(i)
                starts.append(robot.block if robot.block is not None else self._starts[i])
        for i, tau in zip(working, self.transit.risks_of(starts, team.block_status)):
            orders = self.mdp.assign_actions[i]
            moving = tau > 0.0
            if possible is not None:
                moving &= possible[orders]
            if not moving.any():
                continue
            lost = self._table_rows(LeaderState(
                state.working[:i] + (0,) + state.working[i + 1:], state.partition_status,
                state.assigned, state.goals, state.standby))
            for row, now, gone in zip((q_row, reference), at_state[::2], lost[::2]):
                if row is not None and now is not None and gone is not None:
                    row[orders] -= tau * (now[orders] - gone[orders])
            if q_stderr is not None and lost[1] is not None:
                q_stderr[orders] = np.hypot((1.0 - tau) * q_stderr[orders],
                                            tau * lost[1][orders])
        return q_row, q_stderr, reference

    def _table_rows(self, state: LeaderState) -> Rows:
        """
        Return the rows of Q, its standard errors and the reference at ``state``.

        With ``transit``, kept for the next reads: a decision reads its state's and each
        moving robot's lost state's, and the team's state changes seldom. Without, read
        each time (a table of random rows, ``random``'s, gives a new row each read).
        """
        kept = self._rows.get(state)
        if kept is not None:
            return kept
        tables = (self.q, self.q_stderr, self.reference)
        read = iter(self.mdp.table_rows([t for t in tables if t is not None], state))
        first, second, third = (None if t is None else next(read) for t in tables)
        rows: Rows = (first, second, third)
        if self.transit is not None:
            if len(self._rows) >= ROWS_CACHED:
                self._rows.clear()
            self._rows[state] = rows
        return rows

    def _table_values(self) -> tuple[NDArray[np.float64], NDArray[np.float64] | None,
                                     NDArray[np.float64]]:
        """
        Return R + gamma V (V = max_a Q) of the table and the reference, and the priors.

        Once per policy (:meth:`fresh` shares them): ``belief_q`` reads one entry per
        successor. Shape (S, 1), or (S, 2) with the reference's second; the standard
        errors (of the table's), shape (S,), or None; the model's prior goal masses.
        """
        q = np.asarray(self.q)
        best = q.argmax(axis=1)
        rows = np.arange(len(best))
        rewards = self.mdp.state_rewards()
        tables = [q[rows, best]] + ([] if self.reference is None
                                    else [self.reference.max(axis=1)])
        return (np.ascontiguousarray((rewards + self.gamma * np.stack(tables)).T),
                None if self.q_stderr is None else self.gamma * self.q_stderr[rows, best],
                self._goal_mass())

    def _tested_choice(self, q: NDArray[np.float64], se: NDArray[np.float64],
                       reference: NDArray[np.float64] | None,
                       possible: NDArray[np.bool_]) -> int:
        """Return the reference's choice unless the learned row beats it significantly."""
        base = self.mdp.noop if reference is None else self._choice(reference, possible)
        margin = np.maximum(self.switch_rtol * max(1.0, abs(q[base])),
                            SIGNIFICANCE_Z * np.sqrt(se * se + se[base] ** 2))
        values = np.where(possible & (q - q[base] > margin), q, -np.inf)
        if not np.isfinite(values).any():
            return base
        return int(greedy_actions(values[np.newaxis, :])[0])

    def _goal_mass(self) -> NDArray[np.float64]:
        """Return the live team's model's prior goal masses (the belief's starting point)."""
        assert isinstance(self.mdp, TeamLeaderMDP | LumpedLeaderMDP)
        return self.mdp.goal_mass


def _plans_on_beliefs(mdp: LeaderModel | LumpedLeaderMDP) -> bool:
    """Return True for the live team's model, which has goal masses (and ``belief_q``)."""
    return isinstance(mdp.model if isinstance(mdp, LumpedLeaderMDP) else mdp, TeamLeaderModel)
