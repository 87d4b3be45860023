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
    n(s) = sum_k (1 - g_k) sum_j m_kj [no active working agent is assigned to partition j]

with ``m_kj`` the prior mass of goal k in partition j (what the building file's
``goals:`` say, :meth:`~hrl_search_core.building.Building.partition_prior`): n(s) is the
expected number of open goals whose survivor lies in a partition nobody searches. "Keep a
searcher where open goals are likely", and, since a failed robot (``a_i = 0``) and a
standby one (``sb_i = 0``) search nothing, "a lost robot's partition needs a searcher"
when an open goal is likely there. ``e^n - 1`` is 0 when every partition holding prior
mass of an open goal is searched, in the exponential form of the paper's other terms.
The paper tables (``scripts/paper_tables.sh``) keep the paper's own
:class:`~hrl_search_core.leader.LeaderMDP`.

*Goals spread over partitions* (our reading, ``docs/paper_readings.md``): the paper gives
each goal one likely partition (``p_goal_likely`` there, ``p_goal_elsewhere`` elsewhere).
A prior may spread a goal over several (``tee.yaml``: goal 1 in either lower wing; a
uniform prior over all), and one likely partition per goal then leaves the others
unsearched. Here goal k's per-step chance for one active agent in partition j is the
mixture over where its survivor is, ``m_kj p_goal_likely + (1 - m_kj) p_goal_elsewhere``,
and the cover term counts the mass. For a goal whose prior lies in one partition (the
paper's building, ``large.yaml``) both are the paper's model exactly.

*Search by block* (ours): a robot searches its partition a block at a time, so what it
can find in a step is the mass of a block, the partition's mass over its blocks, not the
partition's mass. The goal chance reads ``e_kj = min(1, m_kj s / n_j)`` in place of
``m_kj``, ``n_j`` partition j's blocks and ``s`` the mean partition's (``search_scale``,
``s / n_j``): ``p_goal_likely`` is read as the paper's chance for a partition of the
building's mean size that holds the whole goal. The cover term still counts the mass.
Partitions alike leave ``search_scale`` empty (all 1): the model and its cached tables as
before. Without it, with a prior uniform by block, a partition of 4 blocks held less
mass than one of 6 and a robot there was worth less: the planned leader took the small
partition's only robot out of it after its first move (``line.yaml``).

*Belief* (ours): the state {A, B, C, G, Sb} of eq. (1) keeps no belief, so a partition
searched without a find would keep its prior mass, and with a uniform prior the policy
kept a robot where it had searched (a partition seen friendly is safer than an unknown
one; a one-robot building was never searched past its first partition). The leader
keeps a belief over where each open goal's survivor may still be
(:class:`~hrl_search_core.goal_belief.GoalBelief`) and, once its masses depart from the
prior's, plans one step on them: :meth:`TeamLeaderMDP.belief_q` is this model's backup
with the belief's masses in the goal chances and the cover term, over the table's values
(solved or learned for the prior) for what follows. Solving a model per belief would be
exact, but a belief is continuous and the larger building's tables take minutes each;
the one-step lookahead is the usual approximation of a belief MDP by its underlying
MDP's values. The tables themselves are solved for the prior, as before.

*Hostile*: the transitions are Fig. 2's with one probability of ours: a working agent in a
hostile partition fails with 0.05 per step (the unknown partition's), not the paper
model's 0.2. With 0.2, and 0 on standby, the policy fled every partition where fire was
seen and rested its spare robots; in the building a robot is destroyed only in a burning
block (0.02 per step) and members avoid blocks known to burn, so a partition with fire is
far less deadly than that. On the larger building (every wing starts with a fire) the
paper's value sent robots across the building at each change of a partition's status.

The weight: an uncovered goal costs ``lambda_7 (e - 1)`` per step, which must outweigh
what the paper's terms gain by keeping every robot out of a hostile partition
(``lambda_2 e^{sum a}`` for the risk ``p_fail_hostile``, and the standby penalty): 20
makes the trained policy send a searcher to every open goal's partition in the states
the old rules forced, checked in ``test_leader_extension.py``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import functools
import math
from typing import Callable

from hrl_search_core.building import Building
from hrl_search_core.leader import ActionKind, LeaderMDP, LeaderParams, LeaderState
from hrl_search_core.leader.lumped import LumpedLeaderMDP
from hrl_search_core.leader.model import Digits, full_states, LeaderModel, MAX_LEADER_STATES
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class TeamLeaderParams(LeaderParams):
    """:class:`LeaderParams` plus the goal-cover weight of the live team's reward."""

    lambda_goal_cover: float = 20.0
    """lambda_7: weight of the penalty e^{open goals without a searcher} - 1 (ours)."""
    goal_partition_priors: tuple[tuple[float, ...], ...] = ()
    """m_kj: per goal k, P(its survivor is in partition j), j = 1..r, each row summing to
    1; empty: all of goal k's mass in its likely partition (``goal_partitions``)."""
    p_fail_hostile: float = 0.05
    """P(working agent fails in one step | active, its partition hostile): the unknown
    partition's 0.05, not the paper model's 0.2 (module docstring, "Hostile")."""
    search_scale: tuple[float, ...] = ()
    """Per partition j = 1..r, the mean partition's blocks over partition j's: a robot
    searches a block at a time, so the mass it searches in a step is m_kj times this
    (module docstring, "Search by block"); empty: partitions alike, all 1."""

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
        for row in self.goal_partition_priors:
            if any(not 0.0 <= m <= 1.0 for m in row) or not math.isclose(sum(row), 1.0):
                raise ValueError('goal_partition_priors rows must be probabilities summing '
                                 f'to 1, got {row!r}')
        if any(not (math.isfinite(x) and x > 0.0) for x in self.search_scale):
            raise ValueError(f'search_scale entries must be finite and > 0, got '
                             f'{self.search_scale!r}')


SuccessorRows = Callable[[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64],
                          NDArray[np.int64], NDArray[np.int64]], NDArray[np.int64]]
"""(C and Sb after each action, A', B', G' outcomes) -> table rows (belief_basis)."""


@dataclass(frozen=True)
class BeliefBasis:
    """
    One state's part of :meth:`TeamLeaderModel.belief_q` that the goal masses do not change.

    Per action a and outcome g of the open goals (G'): what follows, summed over the
    outcomes of B' and A' with their probabilities.
    """

    values: NDArray[np.float64]
    """sum_{B', A'} T W, shape (A, G') or (A, G', K); with the prior's cover term taken
    out (added back as a cost in ``W``'s R)."""
    variance: NDArray[np.float64] | None
    """sum_{B', A'} T^2 se^2, shape (A, G'); None without standard errors."""
    reach: NDArray[np.float64] | None
    """P(A' | s, a), shape (A, A'); None without the cover term."""
    uncovered: NDArray[np.float64] | None
    """1 if no active searcher is in partition j after A', shape (A A', r) (rows: a then
    A'); None without the cover term."""
    active: NDArray[np.int64]
    """a_i sb_i after each action, shape (p, A)."""
    assigned: NDArray[np.int64]
    """c_i after each action (0-based partitions), shape (p, A)."""
    goals: NDArray[np.int64]
    """g_k now, shape (q,)."""
    g_next: NDArray[np.int64]
    """g_k per outcome of G', shape (q, G')."""


class TeamLeaderModel(LeaderModel):
    """
    The leader model of section 3.1 with the goal-cover term in its reward (module docstring).

    Everything else (states, actions, Fig. 2's factors) is the paper's model; :attr:`params`
    is a :class:`TeamLeaderParams`, so the policy cache's key (which includes the
    parameters) tells this model's tables from the paper's. Its tables are
    :class:`TeamLeaderMDP`'s (every state) or, for a team too large for those,
    :class:`~hrl_search_core.leader.lumped.LumpedLeaderMDP`'s (robots alike).
    """

    params: TeamLeaderParams

    def __init__(self, n_agents: int, n_partitions: int, n_goals: int,
                 params: LeaderParams | None = None) -> None:
        """
        Build the model; ``params`` defaults to ``TeamLeaderParams()``.

        :raises TypeError: if ``params`` is a plain :class:`LeaderParams`.
        :raises ValueError: as :class:`LeaderModel`, or if ``goal_partition_priors`` is not
            one row of r entries per goal.
        """
        params = params if params is not None else TeamLeaderParams()
        if not isinstance(params, TeamLeaderParams):
            raise TypeError('TeamLeaderModel needs TeamLeaderParams (the paper model is '
                            'LeaderModel)')
        priors = params.goal_partition_priors
        if priors and (len(priors) != n_goals or any(len(m) != n_partitions for m in priors)):
            raise ValueError(f'goal_partition_priors needs {n_goals} rows of {n_partitions} '
                             f'entries, got {priors!r}')
        if params.search_scale and len(params.search_scale) != n_partitions:
            raise ValueError(f'search_scale needs {n_partitions} entries, got '
                             f'{params.search_scale!r}')
        super().__init__(n_agents, n_partitions, n_goals, params)

    @property
    def goal_mass(self) -> NDArray[np.float64]:
        """Return m[k, j], goal k's prior mass in partition j (0-based), shape (q, r)."""
        if self.params.goal_partition_priors:
            return np.array(self.params.goal_partition_priors, dtype=np.float64).reshape(
                self.n_goals, self.n_partitions)
        mass = np.zeros((self.n_goals, self.n_partitions))
        mass[np.arange(self.n_goals), list(self.goal_partitions)] = 1.0
        return mass

    @functools.cached_property
    def search_scale(self) -> NDArray[np.float64]:
        """Return the search scale per partition, shape (r,) (all 1: partitions alike)."""
        scale = np.array(self.params.search_scale or (1.0,) * self.n_partitions)
        scale.flags.writeable = False
        return scale

    def _goal_table(self) -> NDArray[np.float64]:
        """p_goal[k, j] of the prior masses (:meth:`goal_chances`)."""
        return self.goal_chances(self.goal_mass)

    def goal_chances(self, mass: NDArray[np.float64]) -> NDArray[np.float64]:
        """
        Return p_goal[k, j] = e_kj p_goal_likely + (1 - e_kj) p_goal_elsewhere (docstring).

        ``e_kj = min(1, m_kj search_scale_j)``, the mass a robot in partition j searches
        per step, as a share of what it would in a partition of the mean size ("Search by
        block").

        :param mass: m[k, j], shape (q, r).
        """
        prm = self.params
        share = np.minimum(1.0, mass * self.search_scale)
        return share * prm.p_goal_likely + (1.0 - share) * prm.p_goal_elsewhere

    def uncovered_goals(self, a: Digits, sb: Digits, c: Digits, g: Digits,
                        mass: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """
        Return n(s): the expected number of open goals in a partition with no active searcher.

        :param a: A digits, p broadcastable arrays (or an array of shape (p, ...)).
        :param sb: Sb digits, likewise.
        :param c: C digits, 0-based partitions, likewise.
        :param g: G digits, q arrays.
        :param mass: m[k, j], shape (q, r); None: the prior's (:attr:`goal_mass`).
        :return: the broadcast shape, ``sum_k (1 - g_k) sum_j m_kj [partition j unsearched]``.
        """
        searching = [a_i * sb_i for a_i, sb_i in zip(a, sb)]
        total: NDArray[np.float64] = np.zeros(())
        mass = self.goal_mass if mass is None else mass
        for j in range(self.n_partitions):
            empty = 1 - functools.reduce(np.maximum, [s_i * (c_i == j)
                                                      for s_i, c_i in zip(searching, c)])
            for k in range(self.n_goals):
                if mass[k, j] > 0.0:
                    total = total + mass[k, j] * (1 - g[k]) * empty
        return total

    def rewards_at(self, a: Digits, sb: Digits, c: Digits, b: Digits,
                   g: Digits) -> NDArray[np.float64]:
        """R'(s): the paper's eq. (3) minus the goal-cover penalty, from the digit groups."""
        total = super().rewards_at(a, sb, c, b, g)
        weight = self.params.lambda_goal_cover
        if weight == 0.0 or self.n_goals == 0:
            return total
        return np.asarray(total - weight * (np.exp(self.uncovered_goals(a, sb, c, g)) - 1.0))

    def belief_q(self, state: LeaderState, mass: NDArray[np.float64],
                 next_values: NDArray[np.float64],
                 next_stderr: NDArray[np.float64] | None = None,
                 table_rows: SuccessorRows | None = None
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """
        Return Q_m(s, .): one backup under goal masses ``mass`` (module docstring, "Belief").

        The model's transition and reward with the belief's masses in place of the
        prior's: goal chances :meth:`goal_chances` of ``mass`` and the cover term counting
        ``mass``; ``Q_m(s, a) = sum_{s'} T_m(s' | s, a) (R_m(s') + gamma V(s'))``, given
        ``W = R + gamma V`` of this model (the prior's cover term in R is swapped for the
        belief's). With the prior's masses and a solved V it is the solved Q (a test holds
        both to the kernel's backup). :meth:`belief_basis` then :meth:`belief_backup`: a
        decision reads the same state under several masses, and the first holds what the
        masses do not change.

        :param state: the leader's state s.
        :param mass: m[k, j], shape (q, r), rows summing to 1.
        :param next_values: W(s') = R(s') + gamma V(s'), shape (S,), for a table's V; or
            shape (S, K), K tables' at once (a row per state: one read per successor).
        :param next_stderr: standard errors of ``next_values``, shape (S,), or None.
        :param table_rows: as :meth:`belief_basis`.
        :return: (Q_m(s, a) per action, shape (A,) or (A, K); the standard errors of the
            first from ``next_stderr`` (``sqrt(sum T^2 se^2)``, independent entries), or
            None).
        """
        return self.belief_backup(
            self.belief_basis(state, next_values, next_stderr, table_rows), mass)

    def belief_basis(self, state: LeaderState, next_values: NDArray[np.float64],
                     next_stderr: NDArray[np.float64] | None = None,
                     table_rows: SuccessorRows | None = None) -> BeliefBasis:
        """
        Return what :meth:`belief_q` reads at ``state`` that the goal masses do not change.

        A step's successor factors into unknown partitions (B'), working agents given B'
        (A') and open goals (G'), at most 3^r 2^p 2^q outcomes per action; the masses
        enter only G's factor and the cover term, so the values are summed here over B'
        and A' once, per action and G' outcome.

        :param next_values: as :meth:`belief_q`.
        :param next_stderr: as :meth:`belief_q`.
        :param table_rows: the rows of ``next_values`` the successors are, from C and Sb
            after each action (p, A) and the outcomes of A', B', G' (digits, outcomes),
            shape (A, B' outcomes, A' outcomes, G' outcomes): a lumped table's (robots
            alike); None: their state indices (of :attr:`shape`).
        """
        r, prm = self.n_partitions, self.params
        now = np.array(self.state_digits(state))
        rows, cols, set_to, strides = self._action_digits
        post = np.repeat(now[:, np.newaxis], self.n_actions, axis=1)
        post[rows, cols] = set_to
        c, sb = post[self.c_axes], post[self.sb_axes]
        a_now, g_now = now[self.a_axes], now[self.g_axes]
        active = a_now[:, np.newaxis] * sb
        # The varying digits from the state's own tuples (digit order; plain ints, fast).
        unknown, recovers = BlockStatus.UNKNOWN.value, prm.p_recover > 0.0
        b_var = tuple(j for j, b in enumerate(state.partition_status) if b == unknown)
        a_var = tuple(i for i, a in enumerate(state.working) if a == 1 or recovers)
        g_var = tuple(k for k, g in enumerate(state.goals) if g == 0)
        # Outcomes of B', A', G' (columns), the digits they set and their shift of s'.
        b_strides, a_strides, g_strides = self._group_strides
        b_next, b_shift = _outcomes(state.partition_status, b_var, 3, b_strides)
        a_next, a_shift = _outcomes(state.working, a_var, 2, a_strides)
        g_next, g_shift = _outcomes(state.goals, g_var, 2, g_strides)
        n_actions, n_b, n_a, n_g = self.n_actions, b_next.shape[1], a_next.shape[1], len(g_shift)
        # B' then A' given B', per action; a digit that cannot change has probability 1 of
        # its value (known status, failed agent).
        in_j = c[:, np.newaxis, :] == self._partitions  # agent i in j after a, (p, r, A)
        p_b = np.ones((n_actions, n_b))
        if b_var:
            n_j = (active[:, np.newaxis, :] * in_j).sum(axis=0)
            found = 1.0 - (1.0 - prm.p_discover) ** n_j[list(b_var)]
            for row, j in enumerate(b_var):
                factor = np.stack([1.0 - found[row], found[row] * prm.p_friendly,
                                   found[row] * (1.0 - prm.p_friendly)], axis=-1)
                p_b *= factor[:, b_next[j]]
        fail = np.where(sb[..., np.newaxis] == 1, self._p_fail_by_status[b_next[c]],
                        prm.p_fail_standby)
        alive = np.where(a_now[:, np.newaxis, np.newaxis] == 1, 1.0 - fail, prm.p_recover)
        p_a = np.where(a_next[:, np.newaxis, np.newaxis, :] == 1, alive[..., np.newaxis],
                       1.0 - alive[..., np.newaxis]).prod(axis=0)
        weight = (p_b[..., np.newaxis] * p_a).reshape(n_actions, 1, n_b * n_a)
        if table_rows is None:
            shift = (b_shift[:, np.newaxis, np.newaxis] + a_shift[:, np.newaxis] + g_shift)
            index = (strides @ post)[:, np.newaxis] + shift.reshape(1, -1)
        else:
            index = table_rows(c, sb, a_next, b_next, g_next).reshape(n_actions, -1)
        ahead = next_values[index].reshape(n_actions, n_b * n_a, -1)
        values = (weight @ ahead).reshape((n_actions, n_g) + next_values.shape[1:])
        variance = None
        if next_stderr is not None:
            spread = next_stderr[index].reshape(n_actions, n_b * n_a, n_g) ** 2
            variance = (weight ** 2 @ spread).reshape(n_actions, n_g)
        reach = uncovered = None
        if prm.lambda_goal_cover > 0.0 and self.n_goals:
            # The cover term's n(s') depends on A' and G' only: the prior's (in the table's
            # R) is taken out here, the belief's put in by belief_backup.
            reach = weight.reshape(n_actions, n_b, n_a).sum(axis=1)
            searcher = sb[:, np.newaxis, :] * in_j
            uncovered = 1.0 - (searcher[..., np.newaxis] * a_next[:, np.newaxis, np.newaxis, :]
                               ).max(axis=0)
            uncovered = np.ascontiguousarray(uncovered.reshape(r, -1).T)
            prior = np.exp(uncovered @ (self.goal_mass.T @ (1 - g_next)))
            taken = prm.lambda_goal_cover * (
                reach[:, np.newaxis, :] @ prior.reshape(n_actions, n_a, n_g))[:, 0]
            values = values + (taken[..., np.newaxis] if values.ndim == 3 else taken)
        return BeliefBasis(values, variance, reach, uncovered, active, c, g_now, g_next)

    def belief_backup(self, basis: BeliefBasis, mass: NDArray[np.float64]
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """Return :meth:`belief_q` from its state's ``basis`` and the masses m[k, j]."""
        mass = np.asarray(mass, dtype=np.float64).reshape(self.n_goals, self.n_partitions)
        chances = self.goal_chances(mass)
        achieved = np.where(basis.goals[:, np.newaxis] == 1, 1.0, 1.0 - (
            1.0 - basis.active[np.newaxis] * chances[:, basis.assigned]).prod(axis=1))
        g_next = basis.g_next
        p_g = np.where(g_next[:, np.newaxis, :] == 1, achieved[..., np.newaxis],
                       1.0 - achieved[..., np.newaxis]).prod(axis=0)
        if basis.values.ndim == 3:
            q_row = (p_g[:, np.newaxis, :] @ basis.values)[:, 0]
        else:
            q_row = (p_g * basis.values).sum(axis=1)
        if basis.reach is not None and basis.uncovered is not None:
            belief = np.exp(basis.uncovered @ (mass.T @ (1 - g_next))).reshape(
                basis.reach.shape + (-1,))
            put = self.params.lambda_goal_cover * (
                (basis.reach[:, np.newaxis, :] @ belief)[:, 0] * p_g).sum(axis=1)
            q_row = q_row - (put[:, np.newaxis] if q_row.ndim == 2 else put)
        if basis.variance is None:
            return q_row, None
        return q_row, np.sqrt((p_g ** 2 * basis.variance).sum(axis=1))

    @functools.cached_property
    def _partitions(self) -> NDArray[np.int64]:
        """Return the 0-based partitions as a column, shape (r, 1)."""
        return np.arange(self.n_partitions)[:, np.newaxis]

    @functools.cached_property
    def _group_strides(self) -> tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]:
        """Return the strides of the B, A and G digits in the state index."""
        strides = self._action_digits[3]
        b, a, g = (tuple(int(x) for x in strides[axes])
                   for axes in (self.b_axes, self.a_axes, self.g_axes))
        return b, a, g

    @functools.cached_property
    def _action_digits(self) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64],
                                      NDArray[np.int64]]:
        """Return (digit, action, value) of what each action sets, and the digits' strides."""
        rows, cols, set_to = [], [], []
        for action in range(self.n_actions):
            kind, agent, partition = self.decode_action(action)
            if kind is ActionKind.ASSIGN:
                rows += [self.c_axes[agent], self.sb_axes[agent]]
                cols += [action, action]
                set_to += [partition, 1]
            elif kind is ActionKind.STANDBY:
                rows.append(self.sb_axes[agent])
                cols.append(action)
                set_to.append(0)
        strides = np.cumprod((self.shape[1:] + (1,))[::-1])[::-1].astype(np.int64)
        return np.array(rows), np.array(cols), np.array(set_to), strides


@functools.lru_cache(maxsize=4096)
def _outcomes(now: tuple[int, ...], changing: tuple[int, ...], radix: int,
              strides: tuple[int, ...]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """
    Return the outcomes of a group of digits of which ``changing`` may change (cached).

    :param now: the group's digits now, length n.
    :param changing: which of them may change.
    :param radix: each digit's radix.
    :param strides: each digit's stride in the state index, length n.
    :return: (the group's digits per outcome, shape (n, N); each outcome's shift of the
        state index, shape (N,)); read-only.
    """
    grid = (np.indices((radix,) * len(changing)).reshape(len(changing), -1) if changing
            else np.zeros((0, 1), dtype=np.int64))
    start = np.array(now, dtype=np.int64).reshape(len(now), 1)
    digits = np.repeat(start, grid.shape[1], axis=1)
    digits[list(changing)] = grid
    shift = ((digits - start) * np.array(strides, dtype=np.int64).reshape(-1, 1)).sum(axis=0)
    for table in (digits, shift):
        table.flags.writeable = False
    return digits, shift


class TeamLeaderMDP(TeamLeaderModel, LeaderMDP):
    """The live team's leader model with the full encoding's backups and sampler (every state)."""


def team_leader_mdp(building: Building, params: TeamLeaderParams | None = None
                    ) -> TeamLeaderMDP | LumpedLeaderMDP:
    """
    Return the live team's leader MDP of a building (what the leader node and demo load).

    Each goal's mass per partition comes from the building's goal priors
    (``goal_partition_priors``), and the search scale from its partitions' sizes when they
    differ (``search_scale``), unless ``params`` gives them. The full encoding while it
    fits ``MAX_LEADER_STATES``, else the lumped one, robots alike
    (:mod:`hrl_search_core.leader.lumped`): the same model, exactly, in fewer states.

    :param building: a checked building; only what the team may know is read.
    :param params: defaults to ``TeamLeaderParams()``.
    :raises LeaderModelTooLarge: for a team above ``MAX_LEADER_STATES`` even lumped,
        naming the building, before anything is allocated.
    """
    base = params or TeamLeaderParams()
    if not base.goal_partition_priors:
        base = dataclasses.replace(base, goal_partition_priors=tuple(
            tuple(round(building.partition_prior(k, j), 12)
                  for j in range(1, building.n_partitions + 1))
            for k in range(building.n_goals)))
    sizes = [building.partition_size(j) for j in range(1, building.n_partitions + 1)]
    if not base.search_scale and len(set(sizes)) > 1:
        # Partitions alike keep the scale empty: the same model, and its cached tables.
        base = dataclasses.replace(base, search_scale=tuple(
            round(float(np.mean(sizes)) / size, 12) for size in sizes))
    p, r, q = len(building.robots), building.n_partitions, building.n_goals
    if full_states(p, r, q) <= MAX_LEADER_STATES:
        mdp = TeamLeaderMDP.for_building(building, base)
        assert isinstance(mdp, TeamLeaderMDP)
        return mdp
    model = TeamLeaderModel.for_building(building, base)
    return LumpedLeaderMDP(model, f'building {building.name!r}')
