"""
The leader agent's model of section 3.1: states {A, B, C, G, Sb}, eq. (1)-(3), Fig. 2.

Parameters, states, actions, the factors of the Bayesian network of Fig. 2, reward
(3) and a reference transition. The fast backup is :mod:`.kernel`'s and the batch
sampler :mod:`.sampler`'s; both read this model through its public attributes, and
this module imports neither (:class:`~hrl_search_core.leader.mdp.LeaderMDP` joins
them). Readings of the paper's typos follow ``docs/paper_readings.md`` and are stated where they
are used. Over 400 lines: the docstrings of the paper's model are most of it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import enum
import functools
import itertools
import math
from typing import Any, NamedTuple, Self, Sequence, TYPE_CHECKING

from hrl_search_core.building import likely_partition
from hrl_search_core.mdp import ModelTooLarge, ravel, unravel
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.building import Building

Digits = Sequence[NDArray[np.int64]] | NDArray[np.int64]
"""Digits of a group (agents, partitions or goals): one broadcastable array per member."""

# The partition status digits b_j of vocabulary.BlockStatus as plain ints (the paper's
# "hostile" is HAZARDOUS): numpy takes an IntEnum as a strong int64.
_UNKNOWN, _FRIENDLY, _HOSTILE = (s.value for s in BlockStatus)

TOO_LARGE_WAY_OUT = ('run the leader with policy:=greedy (the frontier leader, no model) '
                     'or policy:=none (rules only), or use fewer robots, partitions or goals')
"""What a refusal of a too-large leader model tells the user to do instead."""
MAX_LEADER_STATES = 10_000_000
"""
Largest exact leader MDP the team builds (S of eq. 1).

Solving it keeps its Q-table (S x A float64) and a few state-sized buffers; the larger
building (p = 4, r = 3, q = 3: 4.5 M states, 17 actions) needs 0.6 GB for Q and took
minutes to solve and train on the project's 2-core machines. 10 M states is about
1.5 GB of Q at 20 actions: still a start-up of tens of minutes, and several tables
(``mdp``, eq. 7, eq. 8) fit beside one another. Four robots in four partitions with four
goals (``four_rooms.yaml``) is 84.9 M states, a 14 GB table and hours of solving; with
robots alike (:mod:`.lumped`) it is 5.0 M. The same limit holds for the lumped count.
"""


class LeaderModelTooLarge(ModelTooLarge):
    """The exact leader MDP of a team would exceed :data:`MAX_LEADER_STATES`; one line why."""


def full_states(n_agents: int, n_partitions: int, n_goals: int) -> int:
    """Return S = 2^p 3^r r^p 2^q 2^p, the states of the leader MDP's full encoding."""
    p, r, q = n_agents, n_partitions, n_goals
    return 2 ** p * 3 ** r * r ** p * 2 ** q * 2 ** p


def check_leader_size(n_agents: int, n_partitions: int, n_goals: int, where: str = '') -> int:
    """
    Return S = 2^p 3^r r^p 2^q 2^p, or refuse a model above :data:`MAX_LEADER_STATES`.

    Called before anything of the model is allocated.

    :param where: what the model is for, e.g. ``"building 'four-rooms'"``, for the message.
    :return: the number of states.
    :raises LeaderModelTooLarge: naming ``where``, the count, the limit and the way out.
    """
    p, r, q = n_agents, n_partitions, n_goals
    n_states = full_states(p, r, q)
    if n_states > MAX_LEADER_STATES:
        raise LeaderModelTooLarge(
            f'{where or "team"}: the exact leader MDP of {p} robots, {r} partitions and '
            f'{q} goals has {n_states:,} states, above the limit of {MAX_LEADER_STATES:,} '
            f'(its Q-table would need {n_states * (p * r + p + 1) * 8 / 1e9:.1f} GB); '
            f'{TOO_LARGE_WAY_OUT}')
    return n_states


@dataclass(frozen=True)
class LeaderParams:
    """
    Weights of reward (3) and the conditional probabilities of the Bayesian network of Fig. 2.

    The paper gives none of these numbers (section 3.1: the probabilities "may be
    available from statistical data"; the lambdas are "positive coefficients").
    The defaults are ours, chosen to respect the paper's priority order (goals,
    then standby agents, then at most two agents per partition, then hostile
    areas); ``docs/paper_tables.md`` says how they were chosen.
    """

    lambda_goals: float = 10.0
    """lambda_1 of eq. (3): weight of exp(number of goals achieved)."""
    lambda_working: float = 2.0
    """lambda_2: weight of exp(number of working agents)."""
    lambda_standby: float = 1.0
    """lambda_3: weight of the penalty exp(number of working agents on standby)."""
    lambda_spread: float = 1.0
    """lambda_4: weight of exp(number of partitions with at most two agents assigned)."""
    lambda_hostile: float = 2.0
    """lambda_5: weight of the penalty exp(number of hostile partitions with > 1 agent)."""
    lambda_unexplored: float = 1.0
    """lambda_6: weight of the penalty exp(number of unknown partitions)."""
    p_fail_unknown: float = 0.05
    """P(working agent fails in one step | active, its partition still unknown)."""
    p_fail_friendly: float = 0.01
    """P(working agent fails in one step | active, its partition friendly)."""
    p_fail_hostile: float = 0.2
    """P(working agent fails in one step | active, its partition hostile)."""
    p_fail_standby: float = 0.0
    """P(working agent fails in one step | on standby), whatever its partition."""
    p_recover: float = 0.0
    """P(failed agent works again after one step); 0 makes failure permanent."""
    p_discover: float = 0.5
    """P(one active agent reveals the status of its unknown partition in one step)."""
    p_friendly: float = 0.5
    """P(a revealed partition is friendly); otherwise it is hostile."""
    p_goal_likely: float = 0.3
    """P(one active agent achieves a goal in one step | it is in the goal's likely partition)."""
    p_goal_elsewhere: float = 0.02
    """P(one active agent achieves a goal in one step | it searches another partition)."""
    goal_partitions: tuple[int, ...] = ()
    """Likely partition of each goal, 1-based; empty: goal k in partition ((k - 1) mod r) + 1."""

    def __post_init__(self) -> None:
        """
        Check the weights and probabilities.

        :raises ValueError: if a weight is negative or not finite, a probability is
            outside [0, 1], or a goal partition is below 1.
        """
        for name in ('lambda_goals', 'lambda_working', 'lambda_standby', 'lambda_spread',
                     'lambda_hostile', 'lambda_unexplored'):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f'{name} must be a finite weight >= 0, got {value!r}')
        for name in ('p_fail_unknown', 'p_fail_friendly', 'p_fail_hostile', 'p_fail_standby',
                     'p_recover', 'p_discover', 'p_friendly', 'p_goal_likely',
                     'p_goal_elsewhere'):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f'{name} must be a probability in [0, 1], got {value!r}')
        for partition in self.goal_partitions:
            if int(partition) != partition or partition < 1:
                raise ValueError(
                    f'goal_partitions must hold 1-based partition numbers, got {partition!r}')


@dataclass(frozen=True)
class LeaderState:
    """
    A readable leader state {A, B, C, G, Sb} of eq. (1); every tuple in the paper's order.

    ``standby`` keeps the paper's convention: ``sb_i = 1`` means agent i is active,
    ``sb_i = 0`` means it is on standby.
    """

    working: tuple[int, ...]
    """A: a_i = 1 agent i works, 0 it has failed; length p."""
    partition_status: tuple[int, ...]
    """B: b_j = 0 unknown, 1 friendly, 2 hostile; length r."""
    assigned: tuple[int, ...]
    """C: c_i = partition assigned to agent i, 1-based (1..r); length p."""
    goals: tuple[int, ...]
    """G: g_k = 1 goal k achieved, 0 not yet; length q."""
    standby: tuple[int, ...]
    """Sb: sb_i = 1 agent i active, 0 on standby (paper's convention); length p."""

    @classmethod
    def from_strings(cls, working: str, partition_status: str, assigned: str, goals: str,
                     standby: str) -> LeaderState:
        """
        Build a state from digit strings as printed in the paper's Table 3, e.g. ``'112'``.

        :param working: A, one digit per agent.
        :param partition_status: B, one digit per partition.
        :param assigned: C, one 1-based digit per agent.
        :param goals: G, one digit per goal.
        :param standby: Sb, one digit per agent.
        :return: the state.
        """
        def digits(text: str) -> tuple[int, ...]:
            return tuple(int(ch) for ch in text)

        return cls(digits(working), digits(partition_status), digits(assigned), digits(goals),
                   digits(standby))

    def __str__(self) -> str:
        """Return the state as ``A=111 B=00 C=112 G=00 Sb=111``."""
        def join(values: tuple[int, ...]) -> str:
            return ''.join(str(v) for v in values)

        return (f'A={join(self.working)} B={join(self.partition_status)} '
                f'C={join(self.assigned)} G={join(self.goals)} Sb={join(self.standby)}')


class ActionKind(enum.Enum):
    """The three kinds of leader action of eq. (2)."""

    ASSIGN = 'assign'
    """mu_{i,j}: agent i to partition j, and active."""
    STANDBY = 'standby'
    """mu_sb_i: agent i on standby."""
    NOOP = 'noop'
    """Nothing changes."""


class LeaderAction(NamedTuple):
    """A decoded leader action (:meth:`LeaderModel.decode_action`), 0-based numbers."""

    kind: ActionKind
    agent: int
    """The agent ordered; -1 for NOOP."""
    partition: int
    """The partition assigned; -1 unless ASSIGN."""


class LeaderModel:
    """
    The leader agent's MDP of section 3.1: assign p agents to r partitions and search for q goals.

    ## Description
    One leader assigns p member agents to r partitions of a building, puts agents
    on standby, and tracks which agents work, which partitions are known friendly
    or hostile, and which of q goals (survivors) are achieved. Agents may fail,
    more likely in hostile partitions; an unknown partition is revealed only where
    an active agent searches; goals are achieved by active agents, more likely in
    the goal's likely partition.

    ## Action Space
    ``p * r + p + 1`` discrete actions, eq. (2), numbered from 0 here (the paper
    numbers them from 1, so paper action ``k`` is our index ``k - 1``):

    - ``0 .. p*r - 1``: mu_{i,j}, assign agent i to partition j, index ``(i-1)*r + (j-1)``;
      with p = 3, r = 2, index 1 (paper action 2) sends agent 1 to partition 2.
      The assigned agent becomes active (sb_i = 1): an assignment is an order to work.
    - ``p*r .. p*r + p - 1``: mu_sb_i, put agent i on standby (sb_i = 0), index ``p*r + i - 1``;
      with p = 3, r = 2, index 6 (paper action 7) puts agent 1 on standby.
    - ``p*r + p``: NOOP, nothing changes.

    ## Observation Space
    The state is fully observed, one integer ``0 .. S - 1`` with
    ``S = 2^p * 3^r * r^p * 2^q * 2^p`` (18,432 for p = 3, r = 2, q = 2), the
    mixed-radix (C-order, first digit most significant) index of the digits
    ``(c_1-1, sb_1, ..., c_p-1, sb_p, a_1..a_p, b_1..b_r, g_1..g_q)`` with radices
    ``(r, 2)*p + (2,)*p + (3,)*r + (2,)*q`` (the digits actions set come first,
    which makes the backup fast; the readable order is :class:`LeaderState`'s); :meth:`encode` and
    :meth:`decode` convert to and from :class:`LeaderState`.

    ## Rewards
    Eq. (3) on the state reached, R(t+1) = R(s'), so ``Q(s, a) = E[R(s') + gamma V(s')]``:
    ``l1 e^{sum g} + l2 e^{sum a} - l3 e^{sum a_i (1 - sb_i)} + l4 e^{sum alpha_j}
    - l5 e^{sum beta_j} - l6 e^{sum [b_j = 0]}`` with ``cb_j`` the number of agents
    assigned to partition j, ``alpha_j = [cb_j <= 2]`` and
    ``beta_j = [cb_j > 1 and b_j = 2]``. Readings (docs/paper_readings.md): the standby term
    penalises *working agents put on standby* (the formula's ``sb_i * a_i``
    would penalise active agents, against the prose "no agents are put on
    standby unless the agents have failed"); ``alpha_j`` is 1 for a partition
    with at most two agents (the formula's ``ab_j`` is a typo for ``cb_j <= 2``,
    following "penalizing more than two agents in one search partition");
    ``beta_{i,j}`` does not depend on i, so the double sum is read as one term
    per hostile partition holding more than one agent (the formula's
    ``alpha_i > 1`` is read as ``cb_j > 1``, following "if one agent is present
    in this type of area, it will not change reward value").

    ## Transitions
    Fig. 2 as independent factors given the state after the action's deterministic
    part (C and Sb set by the action):

    - B: a known partition keeps its status; an unknown one is revealed with
      probability ``1 - (1 - p_discover)^n_j`` (n_j active working agents in it),
      friendly with ``p_friendly``, else hostile. No active agent, no change.
    - A: a working active agent fails with ``p_fail_*`` of the status of its
      partition *after* this step's discovery (an agent that walks into a fire
      meets it this step); a standby agent with ``p_fail_standby``; a failed
      agent recovers with ``p_recover``.
    - G: an achieved goal stays achieved; goal k is achieved with
      ``1 - prod_i (1 - p_i)`` over active working agents, ``p_i = p_goal_likely``
      if agent i is in goal k's likely partition, else ``p_goal_elsewhere``.

    ## Starting State
    :meth:`initial_state` gives every agent working and active, agents assigned
    round-robin (agent i to partition ((i-1) mod r) + 1), every partition unknown,
    no goal achieved. The paper's experiments start from chosen states (Table 3);
    the learners draw uniform states ("all of the states are taken randomly").

    ## Termination
    None: the model is an infinite-horizon discounted MDP. Episodes of the
    learners are truncated, never terminated.
    """

    def __init__(self, n_agents: int, n_partitions: int, n_goals: int,
                 params: LeaderParams | None = None) -> None:
        """
        Build the model.

        :param n_agents: p >= 1.
        :param n_partitions: r >= 1.
        :param n_goals: q >= 0.
        :param params: weights and probabilities; defaults to ``LeaderParams()``.
        :raises ValueError: if a size is out of range or ``params.goal_partitions`` does
            not name one partition 1..r per goal.

        Nothing state-sized is allocated here: R(s) is tabulated on first use
        (:meth:`state_rewards`), so a team too large for the table can still be lumped
        (:mod:`.lumped`).
        """
        if n_agents < 1 or n_partitions < 1 or n_goals < 0:
            raise ValueError(
                f'need n_agents >= 1, n_partitions >= 1, n_goals >= 0; got {n_agents}, '
                f'{n_partitions}, {n_goals}')
        self.params = params if params is not None else LeaderParams()
        p, r, q = n_agents, n_partitions, n_goals
        if self.params.goal_partitions:
            if len(self.params.goal_partitions) != q:
                raise ValueError(f'goal_partitions has {len(self.params.goal_partitions)} '
                                 f'entries for {q} goals')
            if max(self.params.goal_partitions) > r:
                raise ValueError(f'goal_partitions {self.params.goal_partitions} names a '
                                 f'partition above {r}')
            goal_partitions = tuple(int(j) - 1 for j in self.params.goal_partitions)
        else:
            goal_partitions = tuple(k % r for k in range(q))
        self.n_agents, self.n_partitions, self.n_goals = p, r, q
        self.goal_partitions = goal_partitions
        """0-based likely partition of each goal."""
        # Digit order: (c_1, sb_1, ..., c_p, sb_p, a_1..a_p, b_1..b_r, g_1..g_q). The
        # digits an action sets lead, so each action's column of Q is an outer
        # broadcast of a contiguous block of U (fast), see _action_view.
        self._shape: tuple[int, ...] = (r, 2) * p + (2,) * p + (3,) * r + (2,) * q
        self.c_axes = [2 * i for i in range(p)]
        """Digit of c_i, per agent i (0-based)."""
        self.sb_axes = [2 * i + 1 for i in range(p)]
        """Digit of sb_i, per agent i."""
        self.a_axes = [2 * p + i for i in range(p)]
        """Digit of a_i, per agent i."""
        self.b_axes = [3 * p + j for j in range(r)]
        """Digit of b_j, per partition j."""
        self.g_axes = [3 * p + r + k for k in range(q)]
        """Digit of g_k, per goal k."""
        self._n_states = int(np.prod(self._shape, dtype=np.int64))
        self._n_actions = p * r + p + 1
        self.noop = p * r + p
        """Index of NOOP."""
        prm = self.params
        self._p_fail_by_status = np.array(
            [prm.p_fail_unknown, prm.p_fail_friendly, prm.p_fail_hostile])
        self._p_goal = self._goal_table()
        self.assign_actions = np.arange(p * r, dtype=np.int64).reshape(p, r)
        """Index of mu_{i,j} (agent i to partition j), 0-based [i, j] (:meth:`decode_action`)."""
        self.standby_actions = np.arange(p * r, p * r + p, dtype=np.int64)
        """Index of mu_sb_i (agent i on standby), 0-based [i]."""

    @classmethod
    def for_building(cls, building: Building, params: LeaderParams | None = None) -> Self:
        """
        Build the model for a building: p robots, r partitions, q goals of its priors.

        Each goal's likely partition is the one its prior makes most likely
        (:func:`~hrl_search_core.building.likely_partition`), unless ``params`` names
        them; the true survivors are never read.

        :param building: a checked building.
        :param params: weights and probabilities; ``goal_partitions`` is filled in.
        :return: the model.
        """
        base = params if params is not None else LeaderParams()
        if not base.goal_partitions:
            base = dataclasses.replace(base, goal_partitions=tuple(
                likely_partition(building, k) for k in range(building.n_goals)))
        return cls(len(building.robots), building.n_partitions, building.n_goals, base)

    @property
    def n_states(self) -> int:
        """Return the number of states S = 2^p 3^r r^p 2^q 2^p."""
        return self._n_states

    @property
    def n_actions(self) -> int:
        """Return the number of actions A = p r + p + 1."""
        return self._n_actions

    @property
    def shape(self) -> tuple[int, ...]:
        """
        Return the radix of each state digit, in encoding order (see the class docstring).

        ``(r, 2) * p + (2,) * p + (3,) * r + (2,) * q``: the digits actions set come
        first, so each action's column of Q is an outer broadcast of a contiguous block
        of the backup's U (fast, see :mod:`.kernel`).
        """
        return self._shape

    def decode_action(self, action: int) -> LeaderAction:
        """
        Decode an action index of eq. (2); the one place that reads the numbering.

        :param action: 0-based index.
        :return: its kind, agent and partition, 0-based.
        :raises ValueError: if the index is out of range.
        """
        p, r = self.n_agents, self.n_partitions
        if not 0 <= action < self.n_actions:
            raise ValueError(f'action {action} outside 0..{self.n_actions - 1}')
        if action < p * r:
            return LeaderAction(ActionKind.ASSIGN, action // r, action % r)
        if action < p * r + p:
            return LeaderAction(ActionKind.STANDBY, action - p * r, -1)
        return LeaderAction(ActionKind.NOOP, -1, -1)

    def action_name(self, action: int) -> str:
        """
        Describe an action with the paper's 1-based numbers.

        :param action: our 0-based index.
        :return: e.g. ``'2: agent 1 -> partition 2'``, ``'7: agent 1 standby'``, ``'10: NOOP'``.
        :raises ValueError: if the index is out of range.
        """
        kind, agent, partition = self.decode_action(action)
        if kind is ActionKind.ASSIGN:
            return f'{action + 1}: agent {agent + 1} -> partition {partition + 1}'
        if kind is ActionKind.STANDBY:
            return f'{action + 1}: agent {agent + 1} standby'
        return f'{action + 1}: NOOP'

    def after_action(self, state: LeaderState, action: int) -> LeaderState:
        """
        Return the state with the action's deterministic part applied (C and Sb set).

        :param state: the state.
        :param action: action index.
        :return: the post-action state, before chance (Fig. 2) moves A, B, G.
        """
        kind, agent, partition = self.decode_action(action)
        assigned, standby = list(state.assigned), list(state.standby)
        if kind is ActionKind.ASSIGN:
            assigned[agent], standby[agent] = partition + 1, 1
        elif kind is ActionKind.STANDBY:
            standby[agent] = 0
        return LeaderState(state.working, state.partition_status, tuple(assigned),
                           state.goals, tuple(standby))

    # Encoding

    def encode(self, state: LeaderState) -> int:
        """
        Map a readable state to its index.

        :param state: the state; ``assigned`` is 1-based.
        :return: index in 0..S-1.
        :raises ValueError: if a tuple has the wrong length or a value its range.
        """
        return int(ravel(tuple(self.state_digits(state)), self.shape))

    def state_digits(self, state: LeaderState) -> list[int]:
        """
        Return a readable state's digits in encoding order (see the class docstring).

        :raises ValueError: if a tuple has the wrong length or a value its range.
        """
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        lengths = (len(state.working), len(state.partition_status), len(state.assigned),
                   len(state.goals), len(state.standby))
        if lengths != (p, r, p, q, p):
            raise ValueError(f'state sizes {lengths} do not match (p, r, p, q, p) = '
                             f'{(p, r, p, q, p)}')
        digits = [0] * len(self.shape)
        for axes, values in ((self.a_axes, state.working), (self.b_axes, state.partition_status),
                             (self.c_axes, tuple(c - 1 for c in state.assigned)),
                             (self.g_axes, state.goals), (self.sb_axes, state.standby)):
            for axis, value in zip(axes, values):
                digits[axis] = int(value)
        for value, radix in zip(digits, self.shape):
            if not 0 <= value < radix:
                raise ValueError(f'state {state} has a value out of range')
        return digits

    def table_row(self, table: Any, state: LeaderState) -> NDArray[np.float64]:
        """Return a table's row for a team state, shape (A,) (``LumpedLeaderMDP`` alike)."""
        return self.table_rows((table,), state)[0]

    def table_rows(self, tables: Sequence[Any], state: LeaderState
                   ) -> list[NDArray[np.float64]]:
        """Return :meth:`table_row` of several tables, the state encoded once."""
        index = self.encode(state)
        return [np.asarray(table[index]) for table in tables]

    def decode(self, index: int) -> LeaderState:
        """
        Map an index to its readable state.

        :param index: in 0..S-1.
        :return: the state; ``assigned`` is 1-based.
        :raises ValueError: if the index is out of range.
        """
        if not 0 <= index < self.n_states:
            raise ValueError(f'state index {index} outside 0..{self.n_states - 1}')
        d = [int(v) for v in unravel(int(index), self.shape)]
        return LeaderState(
            working=tuple(d[x] for x in self.a_axes),
            partition_status=tuple(d[x] for x in self.b_axes),
            assigned=tuple(d[x] + 1 for x in self.c_axes),
            goals=tuple(d[x] for x in self.g_axes), standby=tuple(d[x] for x in self.sb_axes))

    def digits(self, states: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return the digits of many states, shape (n_digits, N)."""
        return unravel(states, self.shape)

    def index(self, digits: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return the indices of many digit columns, shape (N,)."""
        return ravel(digits, self.shape)

    # Bayesian-network factors, vectorised over any broadcastable digit arrays

    def _active(self, a: NDArray[np.int64], sb: NDArray[np.int64]) -> NDArray[np.int64]:
        return a * sb

    def discover_prob(self, j: int, a: NDArray[np.int64], c: NDArray[np.int64],
                      sb: NDArray[np.int64]) -> NDArray[np.float64]:
        """P(unknown partition j revealed) from a, c, sb of shape (p, ...)."""
        n_j = (self._active(a, sb) * (c == j)).sum(axis=0)
        return 1.0 - (1.0 - self.params.p_discover) ** n_j

    def goal_prob(self, k: int, a: NDArray[np.int64], c: NDArray[np.int64],
                  sb: NDArray[np.int64]) -> NDArray[np.float64]:
        """P(unachieved goal k achieved) from a, c, sb of shape (p, ...)."""
        miss = 1.0 - self._active(a, sb) * self._p_goal[k][c]
        return 1.0 - miss.prod(axis=0)

    def fail_prob(self, status: NDArray[np.int64],
                  sb_i: NDArray[np.int64]) -> NDArray[np.float64]:
        """P(working agent fails) from its partition's next status and its sb_i."""
        return np.where(sb_i == 1, self._p_fail_by_status[status], self.params.p_fail_standby)

    def _goal_table(self) -> NDArray[np.float64]:
        """
        Return p_goal[k, j]: one active agent in partition j achieves open goal k in one step.

        The paper's: ``p_goal_likely`` in goal k's likely partition, ``p_goal_elsewhere``
        in the others.
        """
        prm = self.params
        table = np.full((self.n_goals, self.n_partitions), prm.p_goal_elsewhere)
        for k, j in enumerate(self.goal_partitions):
            table[k, j] = prm.p_goal_likely
        return table

    def rewards_at(self, a: Digits, sb: Digits, c: Digits, b: Digits,
                   g: Digits) -> NDArray[np.float64]:
        """
        Return R(s) of eq. (3) from the digit groups of states (the one definition of R).

        Each group is a sequence of broadcastable integer arrays, one per agent, partition
        or goal (rows of a digit array, or sparse grids), so a term is computed on the
        digits it reads and broadcast only where terms meet.

        :param a: A, p arrays.
        :param sb: Sb, p arrays.
        :param c: C, 0-based, p arrays.
        :param b: B, r arrays.
        :param g: G, q arrays.
        :return: the broadcast shape of the digits.
        """
        prm = self.params
        cb = [sum(c_i == j for c_i in c) for j in range(self.n_partitions)]
        total = prm.lambda_goals * np.exp(sum(g, np.int64(0)))
        total = total + prm.lambda_working * np.exp(sum(a))
        total = total - prm.lambda_standby * np.exp(sum(a_i * (1 - sb_i)
                                                        for a_i, sb_i in zip(a, sb)))
        total = total + prm.lambda_spread * np.exp(sum(n <= 2 for n in cb))
        total = total - prm.lambda_hostile * np.exp(sum((n > 1) & (b_j == _HOSTILE)
                                                        for n, b_j in zip(cb, b)))
        return np.asarray(total - prm.lambda_unexplored * np.exp(sum(b_j == _UNKNOWN
                                                                     for b_j in b)))

    def digit_groups(self, digits: Digits) -> tuple[Digits, Digits, Digits, Digits, Digits]:
        """Split digits in encoding order into the (A, Sb, C, B, G) of :meth:`rewards_at`."""
        return tuple([digits[x] for x in axes] for axes in (  # type: ignore[return-value]
            self.a_axes, self.sb_axes, self.c_axes, self.b_axes, self.g_axes))

    @functools.cached_property
    def _rewards(self) -> NDArray[np.float64]:
        """R(s) of every state: :meth:`rewards_at` on the sparse grid of the mixed radix."""
        grid = np.indices(self.shape, sparse=True)
        table = np.ascontiguousarray(np.broadcast_to(
            self.rewards_at(*self.digit_groups(grid)), self.shape)).reshape(-1)
        table.flags.writeable = False
        return table

    def state_rewards(self) -> NDArray[np.float64]:
        """
        Return R(s) of eq. (3) for every state (tabulated on first use).

        :return: shape (S,); read-only.
        """
        return self._rewards

    def state_reward(self, state: LeaderState) -> float:
        """
        Return R(s) of eq. (3) for one state (see the class docstring for the readings).

        :param state: the state.
        :return: the reward.
        """
        return float(self.rewards_at(*self.digit_groups(np.array(self.state_digits(state)))))

    def placed(self, table: NDArray[np.float64], axes: list[int]) -> NDArray[np.float64]:
        """Reshape a table whose axes are the digits ``axes`` to broadcast over the radix."""
        order = np.argsort(axes)
        shape = [1] * len(self.shape)
        for axis in axes:
            shape[axis] = self.shape[axis]
        return np.ascontiguousarray(np.transpose(table, order)).reshape(shape)

    def factor_weights(self, support: bool) -> list[tuple[int, list[list[NDArray[np.float64]]]]]:
        """
        Weights of each factor's contraction.

        Each entry is ``(axis, weights)`` with ``weights[v][u]`` the broadcastable
        probability of next digit u given current digit v on that axis (the others
        are the factor's parents). In support mode each weight is replaced by
        ``[weight > 0]``, so contracting a tensor of ones counts successors.
        """
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        prm = self.params

        def w(x: NDArray[np.float64] | float) -> NDArray[np.float64]:
            arr = np.asarray(x, dtype=np.float64)
            return (arr > 0).astype(np.float64) if support else arr

        out: list[tuple[int, list[list[NDArray[np.float64]]]]] = []
        # A first: its parent B is the *next* status, still an axis of the tensor.
        b_axes = self.b_axes
        bgrid = np.indices((3,) * r)
        for i in range(p):
            c_axis, sb_axis = self.c_axes[i], self.sb_axes[i]
            status = np.stack([bgrid[j] for j in range(r)], axis=-1)
            fail = np.stack([np.full(status.shape, prm.p_fail_standby),
                             self._p_fail_by_status[status]], axis=-1)
            fail_p = self.placed(fail, b_axes + [c_axis, sb_axis])
            weights = [[w(1.0 - prm.p_recover), w(prm.p_recover)],
                       [w(fail_p), w(1.0 - fail_p)]]
            out.append((self.a_axes[i], weights))
        ctx = np.indices((2,) * p + (r,) * p + (2,) * p)
        a, c, sb = ctx[:p], ctx[p:2 * p], ctx[2 * p:]
        ctx_axes = self.a_axes + self.c_axes + self.sb_axes
        for j in range(r):
            d = self.placed(self.discover_prob(j, a, c, sb), ctx_axes)
            weights = [[w(1.0 - d), w(d * prm.p_friendly), w(d * (1.0 - prm.p_friendly))],
                       [w(0.0), w(1.0), w(0.0)], [w(0.0), w(0.0), w(1.0)]]
            out.append((self.b_axes[j], weights))
        for k in range(q):
            pi = self.placed(self.goal_prob(k, a, c, sb), ctx_axes)
            out.append((self.g_axes[k], [[w(1.0 - pi), w(pi)], [w(0.0), w(1.0)]]))
        return out

    # Transitions (the reference; the fast backup is the kernel's)

    def apply_action(self, digits: NDArray[np.int64], action: int) -> None:
        """Set C and Sb of digit columns (n_digits, N) in place: an action's fixed part."""
        kind, agent, partition = self.decode_action(action)
        if kind is ActionKind.ASSIGN:
            digits[self.c_axes[agent]] = partition
            digits[self.sb_axes[agent]] = 1
        elif kind is ActionKind.STANDBY:
            digits[self.sb_axes[agent]] = 0

    def transition_entries(self, action: int, states: NDArray[np.int64] | None = None
                           ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
        """
        Enumerate T(s, action, s') > 0, for tests, the tables and the pymdptoolbox benchmark.

        Loops over the 2^p 3^r 2^q outcomes of (A', B', G'), vectorised over states;
        meant for small models or a few states.

        :param action: action index.
        :param states: source states, shape (N,); all states if None.
        :return: (s, s', probability), three arrays of equal length.
        """
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        prm = self.params
        states = (np.arange(self.n_states) if states is None
                  else np.asarray(states, dtype=np.int64))
        n = len(states)
        d = self.digits(states)
        self.apply_action(d, action)
        a, b, c = d[self.a_axes], d[self.b_axes], d[self.c_axes]
        g, sb = d[self.g_axes], d[self.sb_axes]
        disc = [self.discover_prob(j, a, c, sb) for j in range(r)]
        goal = [self.goal_prob(k, a, c, sb) for k in range(q)]
        src, dst, prob = [], [], []
        for outcome in itertools.product(*([range(2)] * p + [range(3)] * r + [range(2)] * q)):
            a_n, b_n, g_n = outcome[:p], outcome[p:p + r], outcome[p + r:]
            pr = np.ones(n)
            for j, bj in enumerate(b_n):
                unknown = b[j] == _UNKNOWN
                p_unknown = {_UNKNOWN: 1.0 - disc[j], _FRIENDLY: disc[j] * prm.p_friendly,
                             _HOSTILE: disc[j] * (1.0 - prm.p_friendly)}[bj]
                pr *= np.where(unknown, p_unknown, (b[j] == bj).astype(np.float64))
            b_next = np.array(b_n)
            for i, ai in enumerate(a_n):
                fail = self.fail_prob(b_next[c[i]], sb[i])
                alive = np.where(a[i] == 1, 1.0 - fail, prm.p_recover)
                pr *= alive if ai == 1 else 1.0 - alive
            for k, gk in enumerate(g_n):
                achieved = np.where(g[k] == 1, 1.0, goal[k])
                pr *= achieved if gk == 1 else 1.0 - achieved
            keep = pr > 0
            nd = d[:, keep].copy()
            nd[self.a_axes] = np.array(a_n)[:, None]
            nd[self.b_axes] = b_next[:, None]
            if q:
                nd[self.g_axes] = np.array(g_n)[:, None]
            src.append(states[keep])
            dst.append(self.index(nd))
            prob.append(pr[keep])
        return np.concatenate(src), np.concatenate(dst), np.concatenate(prob)

    def transition(self, state: LeaderState, action: int) -> list[tuple[LeaderState, float]]:
        """
        Return the distribution of next states of one state (from :meth:`transition_entries`).

        :param state: the current state.
        :param action: action index.
        :return: ``[(next state, probability), ...]``, probabilities summing to 1.
        """
        _, dst, prob = self.transition_entries(action, np.array([self.encode(state)]))
        return [(self.decode(int(s)), float(p)) for s, p in zip(dst, prob)]

    def initial_state(self) -> LeaderState:
        """
        Return the starting state: all working and active, round-robin assignment, all unknown.

        :return: the state.
        """
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        return LeaderState((1,) * p, (0,) * r, tuple(i % r + 1 for i in range(p)), (0,) * q,
                           (1,) * p)
