"""
The leader MDP with robots alike: one state per multiset of agents, for teams too large.

The leader model of section 3.1 treats its agents alike. Reward (3) and the live team's
goal-cover term are sums and maxima over agents; in Fig. 2 a partition's discovery and a
goal's chance depend on how many active working agents search where, and each agent
fails or recovers by its own partition's next status and its own standby digit. Renaming
the agents (permuting the triples (c_i, sb_i, a_i)) therefore maps the model onto itself:
T and R are unchanged, and so are V* and Q* (with the action renamed alike). The states
that differ only by such a renaming can be lumped into one, exactly (model minimisation
by symmetry: Givan, Dean and Greig 2003, "Equivalence notions and model minimization in
Markov decision processes"; Ravindran and Barto 2001, "Symmetries and model minimization
in Markov decision processes").

A lumped state is the multiset of agent *types* t = (c, sb, a) (4 r of them) with B and
G: ``C(4 r + p - 1, p) * 3^r * 2^q`` states instead of ``(4 r)^p * 3^r * 2^q``. Four
robots in four partitions with two goals are 1,255,824 states instead of 21,233,664,
and with four goals 5,023,296 instead of 84,934,656. A multiset is stored as its agents'
types sorted (its *canonical* order); an action names an agent by its place in that
order. :meth:`LumpedLeaderMDP.table_row` reads a table row for a real team state, its
actions back in the team's own agent numbering.

Which model the team plans on: the paper's full encoding while it fits
(``MAX_LEADER_STATES``; every table measured before this module used it), this one
above (:func:`~hrl_search_core.leader_extension.team_leader_mdp`). For value iteration
both give the same values and, up to ties between agents alike, the same actions. The
learned tables differ: episodes restart from states drawn uniformly over *lumped*
states, and a sampled step lands on one lumped state for all its renamings.
"""

from __future__ import annotations

import itertools
from math import comb
from typing import Any, Sequence, TYPE_CHECKING

from hrl_search_core.leader.model import (
    ActionKind, LeaderModelTooLarge, LeaderState, MAX_LEADER_STATES, TOO_LARGE_WAY_OUT)
from hrl_search_core.mdp import tie_floor, unravel
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.leader.model import LeaderModel

_UNKNOWN = BlockStatus.UNKNOWN.value


def lumped_states(n_agents: int, n_partitions: int, n_goals: int) -> int:
    """Return ``C(4 r + p - 1, p) 3^r 2^q``: the states of the lumped leader MDP."""
    p, r, q = n_agents, n_partitions, n_goals
    return comb(4 * r + p - 1, p) * 3 ** r * 2 ** q


def check_lumped_size(n_agents: int, n_partitions: int, n_goals: int, where: str = '') -> int:
    """
    Return the lumped state count, or refuse a team above ``MAX_LEADER_STATES`` in one line.

    :param where: what the model is for, e.g. ``"building 'crowd'"``, for the message.
    :raises LeaderModelTooLarge: naming ``where``, both counts, the limit and the way out.
    """
    p, r, q = n_agents, n_partitions, n_goals
    n_states = lumped_states(p, r, q)
    if n_states > MAX_LEADER_STATES:
        full = 2 ** p * 3 ** r * r ** p * 2 ** q * 2 ** p
        raise LeaderModelTooLarge(
            f'{where or "team"}: the exact leader MDP of {p} robots, {r} partitions and '
            f'{q} goals has {full:,} states, and {n_states:,} with robots alike, above the '
            f'limit of {MAX_LEADER_STATES:,} (its Q-table would need '
            f'{n_states * (p * r + p + 1) * 8 / 1e9:.1f} GB); {TOO_LARGE_WAY_OUT}')
    return n_states


class AgentOrbits:
    """
    Multisets of p agent types, numbered 0..C(T + p - 1, p) - 1 (T = 4 r types).

    Type ``t = (2 c + sb) * 2 + a`` (c 0-based). A multiset is its types sorted,
    ``t_0 <= ... <= t_{p-1}``; its number is the combinatorial number system's rank of
    the strictly increasing ``u_k = t_k + k``: ``sum_k C(u_k, k + 1)``.

    :param n_agents: p >= 1.
    :param n_partitions: r >= 1.
    """

    def __init__(self, n_agents: int, n_partitions: int) -> None:
        """Tabulate the binomials of the rank and every multiset's sorted types."""
        p, self.n_types = n_agents, 4 * n_partitions
        self.n_agents = p
        self.count = comb(self.n_types + p - 1, p)
        """Number of multisets."""
        self._binom = np.array([[comb(u, k) for k in range(p + 1)]
                                for u in range(self.n_types + p)], dtype=np.int64)
        self._binom_rows: list[list[int]] = self._binom.tolist()
        sorted_types = np.array(list(itertools.combinations_with_replacement(
            range(self.n_types), p)), dtype=np.int64).T
        self.types = np.empty_like(sorted_types)
        """Sorted types of every multiset, shape (p, count), column m for multiset m."""
        self.types[:, self.rank(sorted_types)] = sorted_types

    def rank_one(self, sorted_types: Sequence[int]) -> int:
        """Return :meth:`rank` of one multiset, its types sorted, in plain ints."""
        return sum(self._binom_rows[t + k][k + 1] for k, t in enumerate(sorted_types))

    def rank(self, sorted_types: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return the number of each multiset, given its types sorted, shape (p, N)."""
        k = np.arange(self.n_agents).reshape((-1,) + (1,) * (sorted_types.ndim - 1))
        return np.asarray(self._binom[sorted_types + k, k + 1].sum(axis=0), dtype=np.int64)

    @staticmethod
    def type_of(c: NDArray[np.int64], sb: NDArray[np.int64],
                a: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return agent types ``(2 c + sb) * 2 + a`` (c 0-based)."""
        return (2 * c + sb) * 2 + a

    def digits(self, multisets: NDArray[np.int64]
               ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        """Return (c, sb, a), each shape (p, N), of the canonical agents of multisets (N,)."""
        t = self.types[:, multisets]
        return t // 4, (t // 2) % 2, t % 2


class LumpedLeaderMDP:
    """
    A leader model's MDP over multisets of agents (module docstring); a ``FactoredMDP``.

    The state index is the mixed radix of ``(m, b_1..b_r, g_1..g_q)`` (:attr:`shape`),
    m the multiset number (:class:`AgentOrbits`). Actions are the model's (eq. 2), agent
    i meaning the i-th agent in the canonical order. It backs up (:meth:`q_backup`,
    :meth:`value_backup`, :meth:`greedy_backup`) by contracting Fig. 2's factors on the
    lumped tensor and samples (:meth:`sample_step`) from the same factors.

    :param model: the leader model (paper's or the live team's); read, never changed,
        and never asked for anything state-sized of its own encoding.
    :param where: what the model is for, for a refusal.
    :raises LeaderModelTooLarge: above ``MAX_LEADER_STATES`` lumped states, before
        allocating anything state-sized.
    """

    def __init__(self, model: LeaderModel, where: str = '') -> None:
        """Tabulate what every backup and sample shares: multisets x actions or outcomes."""
        p, r, q = model.n_agents, model.n_partitions, model.n_goals
        self._n_states = check_lumped_size(p, r, q, where)
        self.model = model
        self.orbits = AgentOrbits(p, r)
        n_m = self.orbits.count
        self.shape: tuple[int, ...] = (n_m,) + (3,) * r + (2,) * q
        """Radix of each digit of the lumped state index: m, then B, then G."""
        self._n_b, self._n_g = 3 ** r, 2 ** q
        self._b_weights = 3 ** np.arange(r, dtype=np.int64)[::-1]
        self._g_weights = 2 ** np.arange(q, dtype=np.int64)[::-1]
        """Place value of each B and G digit in the lumped index below m (:meth:`_index`)."""
        c, sb, a = self.orbits.digits(np.arange(n_m))
        self._post = np.empty((n_m, model.n_actions), dtype=np.int64)
        """Multiset after each action, shape (multisets, A)."""
        for action in range(model.n_actions):
            c2, sb2 = c.copy(), sb.copy()
            kind, agent, partition = model.decode_action(action)
            if kind is ActionKind.ASSIGN:
                c2[agent], sb2[agent] = partition, 1
            elif kind is ActionKind.STANDBY:
                sb2[agent] = 0
            self._post[:, action] = self._multiset(c2, sb2, a)
        # Fig. 2 given a multiset x (after the action): discovery per partition, goal
        # chance per goal, and each agent's flip (fail, or recover) per next B.
        self._discover = np.stack([model.discover_prob(j, a, c, sb) for j in range(r)])
        self._goal = (np.stack([model.goal_prob(k, a, c, sb) for k in range(q)]) if q
                      else np.zeros((0, n_m)))
        b_next = np.indices((3,) * r).reshape(r, -1)
        flip = np.where(a[..., None] == 1,
                        model.fail_prob(b_next[c], sb[..., None]), model.params.p_recover)
        patterns = np.indices((2,) * p).reshape(p, -1).T
        reached = np.stack([self._multiset(c, sb, a ^ pattern[:, None])
                            for pattern in patterns], axis=1)
        outcome_p = np.ones((n_m, len(patterns), 3 ** r))
        for k, pattern in enumerate(patterns):
            for agent, flips in enumerate(pattern):
                outcome_p[:, k] *= flip[agent] if flips else 1.0 - flip[agent]
        self._flips: list[tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.int64]]] = []
        """Per pattern of flips: the multisets it can happen to (a failed robot cannot fail,
        and recovers only with ``p_recover``), P(it | next B) there, shape (rows, 3^r, 1),
        and the multiset it leads to."""
        for k in range(len(patterns)):
            rows = np.flatnonzero(outcome_p[:, k].any(axis=1))
            self._flips.append((rows, outcome_p[rows, k, :, None], reached[rows, k]))
        self._rewards: NDArray[np.float64] | None = None
        self._columns_of: dict[tuple[int, ...], NDArray[np.int64]] = {}
        """The table columns of each placing of the agents read so far (at most p!)."""

    # What the rest of the core reads, as the full model's

    @property
    def n_states(self) -> int:
        """Return the number of lumped states ``C(4 r + p - 1, p) 3^r 2^q``."""
        return self._n_states

    @property
    def n_actions(self) -> int:
        """Return the number of actions of eq. (2), ``p r + p + 1``."""
        return self.model.n_actions

    @property
    def n_agents(self) -> int:
        """Return p."""
        return self.model.n_agents

    @property
    def n_partitions(self) -> int:
        """Return r."""
        return self.model.n_partitions

    @property
    def n_goals(self) -> int:
        """Return q."""
        return self.model.n_goals

    @property
    def params(self) -> Any:
        """Return the model's parameters (what the policy cache keys on)."""
        return self.model.params

    @property
    def noop(self) -> int:
        """Return the index of NOOP."""
        return self.model.noop

    @property
    def assign_actions(self) -> NDArray[np.int64]:
        """Return the index of mu_{i,j}, [i, j] (0-based; i in the team's numbering)."""
        return self.model.assign_actions

    @property
    def standby_actions(self) -> NDArray[np.int64]:
        """Return the index of mu_sb_i, [i]."""
        return self.model.standby_actions

    def decode_action(self, action: int) -> Any:
        """Decode an action of eq. (2) (the model's)."""
        return self.model.decode_action(action)

    def action_name(self, action: int) -> str:
        """Name an action with the paper's 1-based numbers (the model's)."""
        return self.model.action_name(action)

    def initial_state(self) -> LeaderState:
        """Return the model's starting state."""
        return self.model.initial_state()

    # Encoding

    def _multiset(self, c: NDArray[np.int64], sb: NDArray[np.int64],
                  a: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return the multiset number of agents (c, sb, a), each shape (p, ...)."""
        return self.orbits.rank(np.sort(AgentOrbits.type_of(c, sb, a), axis=0))

    def _index(self, m: NDArray[np.int64], b: NDArray[np.int64],
               g: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return the lumped index of multisets (N,) with B (r, N) and G (q, N) digits."""
        index = m
        for digit in b:
            index = index * 3 + digit
        for digit in g:
            index = index * 2 + digit
        return np.asarray(index, dtype=np.int64)

    def successor_rows(self, c: NDArray[np.int64], sb: NDArray[np.int64],
                       a_next: NDArray[np.int64], b_next: NDArray[np.int64],
                       g_next: NDArray[np.int64]) -> NDArray[np.int64]:
        """
        Return the lumped rows of one state's successors (``belief_basis``'s ``table_rows``).

        :param c: C digits after each action (0-based partitions), shape (p, A); ``sb`` alike.
        :param a_next: A' per outcome, shape (p, Na); ``b_next`` (r, Nb), ``g_next`` (q, Ng).
        :return: shape (A, Nb, Na, Ng).
        """
        m = self._multiset(c[:, :, None], sb[:, :, None], a_next[:, None, :])
        b, g = self._b_weights @ b_next, self._g_weights @ g_next
        return ((m[:, None, :, None] * self._n_b + b[None, :, None, None]) * self._n_g
                + g[None, None, None, :])

    def rows_of(self, full_indices: NDArray[np.int64]) -> NDArray[np.int64]:
        """
        Return the lumped state of each state index of the model's own encoding.

        :param full_indices: indices of ``model.shape``, any shape.
        :return: the same shape.
        """
        model = self.model
        flat = np.asarray(full_indices, dtype=np.int64).reshape(-1)
        d = unravel(flat, model.shape)
        rows = self._index(self._multiset(d[model.c_axes], d[model.sb_axes], d[model.a_axes]),
                           d[model.b_axes], d[model.g_axes])
        return rows.reshape(np.shape(full_indices))

    def _canonical(self, state: LeaderState) -> tuple[int, tuple[int, ...]]:
        """Return (lumped index, place of each team agent in the canonical order)."""
        self.model.state_digits(state)  # checks the state's sizes and ranges
        # One state, in plain ints: a decision reads several, and numpy's per-call cost
        # on arrays of p entries was most of the time.
        types = [(2 * (c - 1) + sb) * 2 + a  # AgentOrbits.type_of
                 for a, c, sb in zip(state.working, state.assigned, state.standby)]
        order = sorted(range(len(types)), key=types.__getitem__)  # agents alike keep theirs
        place = [0] * len(order)
        for k, agent in enumerate(order):
            place[agent] = k
        index = self.orbits.rank_one([types[agent] for agent in order])
        for digit in state.partition_status:
            index = index * 3 + digit
        for digit in state.goals:
            index = index * 2 + digit
        return index, tuple(place)

    def encode(self, state: LeaderState) -> int:
        """Return the lumped index of a team state (its agents in any order)."""
        return self._canonical(state)[0]

    def decode(self, index: int) -> LeaderState:
        """Return the canonical representative of a lumped index (agents sorted by type)."""
        if not 0 <= index < self.n_states:
            raise ValueError(f'state index {index} outside 0..{self.n_states - 1}')
        m, *rest = (int(v) for v in unravel(int(index), self.shape))
        c, sb, a = (tuple(int(v) for v in x[:, 0]) for x in self.orbits.digits(np.array([m])))
        r = self.n_partitions
        return LeaderState(working=a, partition_status=tuple(rest[:r]),
                           assigned=tuple(j + 1 for j in c), goals=tuple(rest[r:]), standby=sb)

    def table_row(self, table: Any, state: LeaderState) -> NDArray[np.float64]:
        """
        Return a table's row for a team state, its actions in the team's agent numbering.

        Agent i of the team is agent ``place[i]`` of the canonical order, so its actions
        read that agent's column; agents alike have equal columns.

        :param table: shape (S, A), lumped rows (anything indexable by a row).
        :param state: the team's state.
        :return: shape (A,).
        """
        return self.table_rows((table,), state)[0]

    def table_rows(self, tables: Sequence[Any], state: LeaderState
                   ) -> list[NDArray[np.float64]]:
        """Return :meth:`table_row` of several tables, the state placed once."""
        index, place = self._canonical(state)
        columns = self._columns(place)
        return [np.asarray(table[index])[columns] for table in tables]

    def _columns(self, place: tuple[int, ...]) -> NDArray[np.int64]:
        """Return the lumped table's column of each team action, agents placed (cached)."""
        columns = self._columns_of.get(place)
        if columns is None:
            p, r, at = self.n_agents, self.n_partitions, np.array(place)
            columns = np.concatenate([(at[:, None] * r + np.arange(r)).reshape(-1),
                                      p * r + at, [self.noop]])
            columns.flags.writeable = False
            self._columns_of[place] = columns
        return columns

    # Rewards and backups

    def state_rewards(self) -> NDArray[np.float64]:
        """Return R(s) of the model at every lumped state (tabulated on first use), read-only."""
        if self._rewards is None:
            r, q = self.n_partitions, self.n_goals
            c, sb, a = (x.reshape(x.shape + (1, 1)) for x in self.orbits.digits(
                np.arange(self.orbits.count)))
            b = np.indices((3,) * r).reshape(r, 1, -1, 1)
            g = np.indices((2,) * q).reshape(q, 1, 1, -1)
            table = np.ascontiguousarray(np.broadcast_to(
                self.model.rewards_at(a, sb, c, b, g),
                (self.orbits.count, self._n_b, self._n_g))).reshape(-1)
            table.flags.writeable = False
            self._rewards = table
        return self._rewards

    def state_reward(self, state: LeaderState) -> float:
        """Return R(s) of one team state."""
        return self.model.state_reward(state)

    def expect(self, next_values: NDArray[np.float64]) -> NDArray[np.float64]:
        """
        Return U(x) = E[W(s') | x] for every post-action lumped state x, factor by factor.

        A' first (it depends on the next B, still an axis of W): each pattern of flips
        leads the multiset to another, with its probability given B'. Then G' and B',
        whose factors depend on x's multiset and their own current digit only.

        :param next_values: W, shape (S,).
        :return: U, shape (S,).
        """
        n_m, n_b, n_g = self.orbits.count, self._n_b, self._n_g
        w = np.asarray(next_values, dtype=np.float64).reshape(n_m, n_b, n_g)
        u = np.zeros_like(w)
        for rows, prob, reached in self._flips:
            u[rows] += prob * w[reached]
        u = u.reshape(self.shape)
        r = self.n_partitions

        def digit(axis: int, value: int) -> NDArray[np.float64]:
            view: NDArray[np.float64] = u[(slice(None),) * axis + (value,)]
            return view

        for k, chance in enumerate(self._goal):  # in place: each row reads the rows kept
            open_, done = digit(1 + r + k, 0), digit(1 + r + k, 1)
            open_ += chance.reshape((n_m,) + (1,) * (open_.ndim - 1)) * (done - open_)
        p_friendly = self.model.params.p_friendly
        for j, found in enumerate(self._discover):
            unknown, friendly, hostile = (digit(1 + j, v) for v in range(3))
            d = found.reshape((n_m,) + (1,) * (unknown.ndim - 1))
            unknown *= 1.0 - d
            unknown += d * (p_friendly * friendly + (1.0 - p_friendly) * hostile)
        return u.reshape(-1)

    def _post_values(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """Return U for ``W = R + gamma V``, shape (multisets, 3^r 2^q)."""
        return self.expect(self.state_rewards() + gamma * values).reshape(self.orbits.count, -1)

    def q_backup(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """Return ``Q[s, a] = U(x(s, a))``, shape (S, A)."""
        post = self._post_values(values, gamma)
        q = np.empty((self.n_states, self.n_actions))
        q3 = q.reshape(self.orbits.count, -1, self.n_actions)
        for action in range(self.n_actions):
            q3[:, :, action] = post[self._post[:, action]]
        return q

    def value_backup(self, values: NDArray[np.float64], gamma: float,
                     out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Return ``max_a Q(s, a)`` per state, without Q (written into ``out`` if given)."""
        post = self._post_values(values, gamma)
        best = (np.empty(self.n_states) if out is None else out).reshape(post.shape)
        np.take(post, self._post[:, 0], axis=0, out=best)
        column = np.empty_like(post)
        for action in range(1, self.n_actions):
            np.maximum(best, np.take(post, self._post[:, action], axis=0, out=column), out=best)
        return best.reshape(-1)

    def greedy_backup(self, values: NDArray[np.float64], gamma: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Return ``(max_a Q, greedy action)``, the lowest index on ties (``TIE_RTOL``)."""
        post = self._post_values(values, gamma)
        best = self.value_backup(values, gamma).reshape(post.shape)
        floor = tie_floor(best)
        arg = np.zeros(post.shape, dtype=np.int64)
        for action in range(self.n_actions - 1, -1, -1):
            np.copyto(arg, action, where=post[self._post[:, action]] >= floor)
        return best.reshape(-1), arg.reshape(-1)

    def sample_step(self, states: NDArray[np.int64], actions: NDArray[np.int64],
                    rng: np.random.Generator) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """
        Sample one transition per (state, action) pair from the factors of Fig. 2.

        One uniform draw per factor: r partitions, then p agents (canonical order), then
        q goals.

        :return: (next lumped states, shape (N,); rewards R(s'), shape (N,)).
        """
        r, q = self.n_partitions, self.n_goals
        states = np.asarray(states, dtype=np.int64)
        n = len(states)
        m, *rest = unravel(states, self.shape)
        b, g = np.array(rest[:r]).reshape(r, n), np.array(rest[r:]).reshape(q, n)
        x = self._post[m, np.asarray(actions, dtype=np.int64)]
        c, sb, a = self.orbits.digits(x)
        u = rng.random((r, n))
        found = self._discover[:, x]
        friendly = u < found * self.model.params.p_friendly
        b = np.where((b == _UNKNOWN) & (u < found), np.where(friendly, 1, 2), b)
        status = np.take_along_axis(b, c, axis=0)
        flip = rng.random(c.shape) < np.where(
            a == 1, self.model.fail_prob(status, sb), self.model.params.p_recover)
        g = g | ((g == 0) & (rng.random((q, n)) < self._goal[:, x]))
        nxt = self._index(self._multiset(c, sb, a ^ flip), b, g)
        return nxt, self.state_rewards()[nxt]

    def belief_q(self, state: LeaderState, mass: NDArray[np.float64],
                 next_values: NDArray[np.float64],
                 next_stderr: NDArray[np.float64] | None = None
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """
        Return the model's one-step backup under goal masses, over lumped values.

        ``TeamLeaderModel.belief_q`` with each successor read from its lumped row; the
        actions are in the team's agent numbering.

        :raises AttributeError: for a model without goal masses (the paper's).
        """
        return self.belief_backup(self.belief_basis(state, next_values, next_stderr), mass)

    def belief_basis(self, state: LeaderState, next_values: NDArray[np.float64],
                     next_stderr: NDArray[np.float64] | None = None) -> Any:
        """
        Return ``TeamLeaderModel.belief_basis`` over lumped values (:meth:`belief_q`).

        A ``leader_extension.BeliefBasis``, typed ``Any`` here: the leader package does not
        import the live team's extension, which imports it.
        """
        return self.model.belief_basis(  # type: ignore[attr-defined]
            state, next_values, next_stderr, table_rows=self.successor_rows)

    def belief_backup(self, basis: Any, mass: NDArray[np.float64]
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """Return ``TeamLeaderModel.belief_backup`` (:meth:`belief_q`)."""
        planned: tuple[NDArray[np.float64], NDArray[np.float64] | None] = (
            self.model.belief_backup(basis, mass))  # type: ignore[attr-defined]
        return planned

    @property
    def goal_mass(self) -> NDArray[np.float64]:
        """Return the model's prior goal masses m[k, j] (the live team's model)."""
        mass: NDArray[np.float64] = self.model.goal_mass  # type: ignore[attr-defined]
        return mass
