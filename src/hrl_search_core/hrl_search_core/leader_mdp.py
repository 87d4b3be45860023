"""
The leader agent's MDP of section 3.1: states {A, B, C, G, Sb}, eq. (1)-(3), Fig. 2.

The model is factored: its transition is the product of the independent
factors of the Bayesian network of Fig. 2, so :meth:`LeaderMDP.q_backup`
contracts the value tensor one factor axis at a time and never builds an
``S x S`` matrix. Readings of the paper's typos follow ``docs/paper_readings.md`` and are
stated where they are used.
"""

from __future__ import annotations

from dataclasses import dataclass
import itertools
import logging
import math
import threading
from typing import Any, TYPE_CHECKING

from hrl_search_core.mdp import bit_thresholds, tie_floor, uniform_bits
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.building import Building

_LOG = logging.getLogger(__name__)

_Plan = list[list[tuple[list[int], NDArray[np.float64]]]]
"""Row operations of the factored backup, per factor (see LeaderMDP._contraction_plan)."""
_Call = tuple[Any, tuple[Any, ...], dict[str, Any]]
"""One prepared numpy call: function, positional and keyword arguments."""

UNKNOWN = 0
FRIENDLY = 1
HOSTILE = 2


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


class LeaderMDP:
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
    :meth:`initial` gives every agent working and active, agents assigned
    round-robin (agent i to partition ((i-1) mod r) + 1), every partition unknown,
    no goal achieved. The paper's experiments start from chosen states (Table 3);
    :meth:`random_states` draws uniform states ("all of the states are taken
    randomly").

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
        self.dims: tuple[int, ...] = (r, 2) * p + (2,) * p + (3,) * r + (2,) * q
        """Radix of each state digit, in encoding order."""
        self._c_ax = [2 * i for i in range(p)]
        self._sb_ax = [2 * i + 1 for i in range(p)]
        self._a_ax = [2 * p + i for i in range(p)]
        self._b_ax = [3 * p + j for j in range(r)]
        self._g_ax = [3 * p + r + k for k in range(q)]
        self._n_states = int(np.prod(self.dims, dtype=np.int64))
        self._n_actions = p * r + p + 1
        self.noop = p * r + p
        """Index of NOOP."""
        self._strides = np.array(
            [int(np.prod(self.dims[k + 1:], dtype=np.int64)) for k in range(len(self.dims))],
            dtype=np.int64)
        prm = self.params
        self._p_fail_by_status = np.array(
            [prm.p_fail_unknown, prm.p_fail_friendly, prm.p_fail_hostile])
        # p_goal[k, j]: one active agent in partition j achieves goal k in one step.
        self._p_goal = np.full((q, r), prm.p_goal_elsewhere)
        for k, j in enumerate(goal_partitions):
            self._p_goal[k, j] = prm.p_goal_likely
        self.reward_table = self._reward_table()
        """R(s) of eq. (3) for every state, shape (S,)."""
        self._reward_t = np.ascontiguousarray(self._cs_major(self.reward_table).T)
        dims = self.dims
        self._view_shapes = [
            (int(np.prod(dims[:c_axis], dtype=np.int64)), dims[c_axis],
             int(np.prod(dims[c_axis + 1:sb_axis], dtype=np.int64)), 2,
             int(np.prod(dims[sb_axis + 1:], dtype=np.int64)))
            for c_axis, sb_axis in zip(self._c_ax, self._sb_ax)]
        self._tables: dict[str, NDArray[np.integer[Any]]] | None = None
        # Place values of the digit groups, for sample_step's integer updates.
        place_b = 3 ** np.arange(r - 1, -1, -1, dtype=np.int64)
        self._b_steps = np.stack([2 * place_b, -place_b], axis=1).reshape(-1)
        self._a_bits = 1 << np.arange(p - 1, -1, -1, dtype=np.int64)
        self._g_bits = 1 << np.arange(q - 1, -1, -1, dtype=np.int64)
        self._plan_cache: _Plan = []
        self._stay: NDArray[np.float64] | None = None
        self._gain: tuple[float, NDArray[np.float64]] | None = None
        self._local = threading.local()

    @classmethod
    def for_building(cls, building: Building, params: LeaderParams | None = None) -> LeaderMDP:
        """
        Build the model for a building: p robots, r partitions, q survivors.

        Each goal's likely partition is its survivor's partition, unless ``params``
        names them.

        :param building: a checked building.
        :param params: weights and probabilities; ``goal_partitions`` is filled in.
        :return: the model.
        """
        base = params if params is not None else LeaderParams()
        if not base.goal_partitions:
            fields = {name: getattr(base, name) for name in base.__dataclass_fields__}
            fields['goal_partitions'] = tuple(s[0] for s in building.survivors)
            base = LeaderParams(**fields)
        return cls(len(building.robots), building.n_partitions, len(building.survivors), base)

    @property
    def n_states(self) -> int:
        """Return the number of states S = 2^p 3^r r^p 2^q 2^p."""
        return self._n_states

    @property
    def n_actions(self) -> int:
        """Return the number of actions A = p r + p + 1."""
        return self._n_actions

    @property
    def n_factor_entries(self) -> int:
        """Entries of the stored factor tables the backup uses (what stands in for T)."""
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        agent_ctx = 2 ** p * r ** p * 2 ** p
        return p * (3 ** r * r * 2) * 2 * 2 + r * agent_ctx * 3 + q * agent_ctx * 2

    def action_name(self, action: int) -> str:
        """
        Describe an action with the paper's 1-based numbers.

        :param action: our 0-based index.
        :return: e.g. ``'2: agent 1 -> partition 2'``, ``'7: agent 1 standby'``, ``'10: NOOP'``.
        :raises ValueError: if the index is out of range.
        """
        p, r = self.n_agents, self.n_partitions
        if not 0 <= action < self.n_actions:
            raise ValueError(f'action {action} outside 0..{self.n_actions - 1}')
        if action < p * r:
            return f'{action + 1}: agent {action // r + 1} -> partition {action % r + 1}'
        if action < p * r + p:
            return f'{action + 1}: agent {action - p * r + 1} standby'
        return f'{action + 1}: NOOP'

    # Encoding

    def encode(self, state: LeaderState) -> int:
        """
        Map a readable state to its index.

        :param state: the state; ``assigned`` is 1-based.
        :return: index in 0..S-1.
        :raises ValueError: if a tuple has the wrong length or a value its range.
        """
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        lengths = (len(state.working), len(state.partition_status), len(state.assigned),
                   len(state.goals), len(state.standby))
        if lengths != (p, r, p, q, p):
            raise ValueError(f'state sizes {lengths} do not match (p, r, p, q, p) = '
                             f'{(p, r, p, q, p)}')
        digits = [0] * len(self.dims)
        for axes, values in ((self._a_ax, state.working), (self._b_ax, state.partition_status),
                             (self._c_ax, tuple(c - 1 for c in state.assigned)),
                             (self._g_ax, state.goals), (self._sb_ax, state.standby)):
            for axis, value in zip(axes, values):
                digits[axis] = int(value)
        for value, radix in zip(digits, self.dims):
            if not 0 <= value < radix:
                raise ValueError(f'state {state} has a value out of range')
        return int(np.ravel_multi_index(digits, self.dims))

    def decode(self, index: int) -> LeaderState:
        """
        Map an index to its readable state.

        :param index: in 0..S-1.
        :return: the state; ``assigned`` is 1-based.
        :raises ValueError: if the index is out of range.
        """
        if not 0 <= index < self.n_states:
            raise ValueError(f'state index {index} outside 0..{self.n_states - 1}')
        d = [int(v) for v in np.unravel_index(int(index), self.dims)]
        return LeaderState(
            working=tuple(d[x] for x in self._a_ax),
            partition_status=tuple(d[x] for x in self._b_ax),
            assigned=tuple(d[x] + 1 for x in self._c_ax),
            goals=tuple(d[x] for x in self._g_ax), standby=tuple(d[x] for x in self._sb_ax))

    def _digits(self, states: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return the digits of many states, shape (n_digits, N)."""
        return np.stack(np.unravel_index(np.asarray(states, dtype=np.int64), self.dims))

    def _index(self, digits: NDArray[np.int64]) -> NDArray[np.int64]:
        """Return the indices of many digit columns, shape (N,)."""
        return np.asarray(self._strides @ digits, dtype=np.int64)

    # Bayesian-network factors, vectorised over any broadcastable digit arrays

    def _active(self, a: NDArray[np.int64], sb: NDArray[np.int64]) -> NDArray[np.int64]:
        return a * sb

    def _discover_prob(self, j: int, a: NDArray[np.int64], c: NDArray[np.int64],
                       sb: NDArray[np.int64]) -> NDArray[np.float64]:
        """P(unknown partition j revealed) from a, c, sb of shape (p, ...)."""
        n_j = (self._active(a, sb) * (c == j)).sum(axis=0)
        return 1.0 - (1.0 - self.params.p_discover) ** n_j

    def _goal_prob(self, k: int, a: NDArray[np.int64], c: NDArray[np.int64],
                   sb: NDArray[np.int64]) -> NDArray[np.float64]:
        """P(unachieved goal k achieved) from a, c, sb of shape (p, ...)."""
        miss = 1.0 - self._active(a, sb) * self._p_goal[k][c]
        return 1.0 - miss.prod(axis=0)

    def _fail_prob(self, status: NDArray[np.int64],
                   sb_i: NDArray[np.int64]) -> NDArray[np.float64]:
        """P(working agent fails) from its partition's next status and its sb_i."""
        return np.where(sb_i == 1, self._p_fail_by_status[status], self.params.p_fail_standby)

    def _reward_table(self) -> NDArray[np.float64]:
        """R(s) of eq. (3), built from per-group tables broadcast over the mixed radix."""
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        prm = self.params
        place = self._placed
        a_axes, b_axes, c_axes = self._a_ax, self._b_ax, self._c_ax
        g_axes, sb_axes = self._g_ax, self._sb_ax
        g = np.indices((2,) * q).sum(axis=0) if q else np.zeros(())
        a = np.indices((2,) * p).sum(axis=0)
        a_sb = np.indices((2,) * p + (2,) * p)
        on_standby = (a_sb[:p] * (1 - a_sb[p:])).sum(axis=0)
        c = np.indices((r,) * p)
        cb = np.stack([(c == j).sum(axis=0) for j in range(r)])
        alpha = (cb <= 2).sum(axis=0)
        b_c = np.indices((3,) * r + (r,) * p)
        cb_bc = np.stack([(b_c[r:] == j).sum(axis=0) for j in range(r)])
        beta = ((cb_bc > 1) & (b_c[:r] == HOSTILE)).sum(axis=0)
        unknown = (np.indices((3,) * r) == UNKNOWN).sum(axis=0)
        total = np.zeros(self.dims)
        total += place(prm.lambda_goals * np.exp(g), g_axes) if q else prm.lambda_goals
        total += place(prm.lambda_working * np.exp(a), a_axes)
        total -= place(prm.lambda_standby * np.exp(on_standby), a_axes + sb_axes)
        total += place(prm.lambda_spread * np.exp(alpha), c_axes)
        total -= place(prm.lambda_hostile * np.exp(beta), b_axes + c_axes)
        total -= place(prm.lambda_unexplored * np.exp(unknown), b_axes)
        return total.reshape(-1)

    def reward(self, state: LeaderState) -> float:
        """
        Return R(s) of eq. (3) for one state (see the class docstring for the readings).

        :param state: the state.
        :return: the reward.
        """
        return float(self.reward_table[self.encode(state)])

    # Backup

    def _placed(self, table: NDArray[np.float64], axes: list[int]) -> NDArray[np.float64]:
        """Reshape a table whose axes are the digits ``axes`` to broadcast over the radix."""
        order = np.argsort(axes)
        shape = [1] * len(self.dims)
        for axis in axes:
            shape[axis] = self.dims[axis]
        return np.ascontiguousarray(np.transpose(table, order)).reshape(shape)

    def _factor_weights(self, support: bool) -> list[tuple[int, list[list[NDArray[np.float64]]]]]:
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
        b_axes = self._b_ax
        bgrid = np.indices((3,) * r)
        for i in range(p):
            c_axis, sb_axis = self._c_ax[i], self._sb_ax[i]
            status = np.stack([bgrid[j] for j in range(r)], axis=-1)
            fail = np.stack([np.full(status.shape, prm.p_fail_standby),
                             self._p_fail_by_status[status]], axis=-1)
            fail_p = self._placed(fail, b_axes + [c_axis, sb_axis])
            weights = [[w(1.0 - prm.p_recover), w(prm.p_recover)],
                       [w(fail_p), w(1.0 - fail_p)]]
            out.append((self._a_ax[i], weights))
        ctx = np.indices((2,) * p + (r,) * p + (2,) * p)
        a, c, sb = ctx[:p], ctx[p:2 * p], ctx[2 * p:]
        ctx_axes = self._a_ax + self._c_ax + self._sb_ax
        for j in range(r):
            d = self._placed(self._discover_prob(j, a, c, sb), ctx_axes)
            weights = [[w(1.0 - d), w(d * prm.p_friendly), w(d * (1.0 - prm.p_friendly))],
                       [w(0.0), w(1.0), w(0.0)], [w(0.0), w(0.0), w(1.0)]]
            out.append((self._b_ax[j], weights))
        for k in range(q):
            pi = self._placed(self._goal_prob(k, a, c, sb), ctx_axes)
            out.append((self._g_ax[k], [[w(1.0 - pi), w(pi)], [w(0.0), w(1.0)]]))
        return out

    def _contraction_plan(self, support: bool) -> _Plan:
        """
        Return :meth:`_factor_weights` as the row operations of :class:`_Workspace`.

        One list per factor, one ``(terms, weights)`` per next-digit row v: ``terms``
        lists the current digits u whose weight is not a 0-d zero, and ``weights``
        stacks their weights, shape (len(terms), S / radix), or (len(terms), 1) if
        all are 0-d; each array weight is expanded to every digit but the factor's
        own, in the cyclic order following it, and flattened, so every product is
        one contiguous loop. A row that is one 0-d unit weight has ``weights`` of
        size 0 (a copy).
        """
        n = len(self.dims)
        plan: _Plan = []
        for axis, rows in self._factor_weights(support):
            rest = list(range(axis, n - 1)) + list(range(axis))
            factor = []
            for row in rows:
                terms = [u for u, weight in enumerate(row)
                         if not (weight.ndim == 0 and float(weight) == 0.0)]
                if len(terms) == 1 and row[terms[0]].ndim == 0 and float(row[terms[0]]) == 1.0:
                    factor.append((terms, np.empty((1, 0))))
                elif all(row[u].ndim == 0 for u in terms):
                    factor.append((terms, np.array([[float(row[u])] for u in terms])))
                else:
                    full = [np.broadcast_to(row[u], self.dims)[(slice(None),) * axis + (0,)]
                            for u in terms]
                    factor.append((terms, np.stack([
                        np.ascontiguousarray(f.transpose(rest)).reshape(-1) for f in full])))
            plan.append(factor)
        return plan

    def _workspace(self) -> _Workspace:
        """Return this thread's backup workspace, built on first use."""
        workspace: _Workspace | None = getattr(self._local, 'workspace', None)
        if workspace is None:
            if not self._plan_cache:
                self._plan_cache = self._contraction_plan(False)
            workspace = _Workspace(self, self._plan_cache)
            self._local.workspace = workspace
        return workspace

    def _cs_major(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """View values of shape (S,) as (C-Sb digits, A-B-G digits)."""
        n_cs = (2 * self.n_partitions) ** self.n_agents
        return np.asarray(values, dtype=np.float64).reshape(n_cs, -1)

    def expect(self, next_values: NDArray[np.float64], support: bool = False
               ) -> NDArray[np.float64]:
        """
        Return U(x) = E[W(s') | x] for every post-action state x, one factor at a time.

        ``x`` has the current A, B, G and the C, Sb the action has set; the
        expectation is over A', B', G' of Fig. 2. ``Q(s, a) = U(x(s, a))`` for
        ``W = R + gamma V``.

        :param next_values: W, shape (S,).
        :param support: count successors instead (see :meth:`n_transitions`).
        :return: U, shape (S,).
        """
        workspace = (_Workspace(self, self._contraction_plan(True)) if support
                     else self._workspace())
        np.copyto(workspace.inputs, self._cs_major(next_values).T)
        return workspace.contract().copy()

    def _post_values(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """
        Return U for ``W = R + gamma V``, in this thread's workspace (valid until the next call).

        W is built directly in the contraction's digit order.
        """
        workspace = self._workspace()
        np.multiply(self._cs_major(values).T, gamma, out=workspace.inputs)
        workspace.inputs += self._reward_t
        return workspace.contract()

    def _action_view(self, post: NDArray[np.float64], action: int
                     ) -> tuple[NDArray[np.float64], tuple[int, ...]]:
        """
        Q[:, action] as a broadcast view of U, over a 5-axis reshape of the radix.

        Only the axes the action sets (c_i and sb_i) are split out, which keeps
        numpy's iteration cheap: the shape is ``(X, r, Y, 2, Z)``.

        :param post: U, shape (S,).
        :param action: action index.
        :return: (view of shape ``shape``, shape).
        """
        p, r = self.n_agents, self.n_partitions
        i = action // r if action < p * r else (action - p * r if action < p * r + p else 0)
        shape = self._view_shapes[i]
        u5 = post.reshape(shape)
        if action < p * r:
            j = action % r
            return np.broadcast_to(u5[:, j:j + 1, :, 1:2, :], shape), shape
        if action < p * r + p:
            return np.broadcast_to(u5[:, :, :, 0:1, :], shape), shape
        return u5, shape

    def q_backup(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """
        Return ``Q[s, a] = sum_s' T(s, a, s') (R(s') + gamma V(s'))``.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :return: Q, shape (S, A).
        """
        post = self._post_values(values, gamma)
        q = np.empty((self.n_states, self.n_actions))
        for action in range(self.n_actions):
            view, shape = self._action_view(post, action)
            q[:, action].reshape(shape)[...] = view
        return q

    def greedy_backup(self, values: NDArray[np.float64], gamma: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """
        Return ``(max_a Q, greedy action)`` without storing Q (lowest index on ties, ``TIE_RTOL``).

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :return: (new values, shape (S,); greedy actions, shape (S,)).
        """
        self._post_values(values, gamma)
        post = self._workspace().result
        best = self._workspace().best_values(np.empty(self.n_states))
        floor = tie_floor(best)
        arg = np.zeros(self.n_states, dtype=np.int64)
        tied = np.empty(self.n_states, dtype=bool)
        # Highest index first, so the lowest tied action is written last.
        for action in range(self.n_actions - 1, -1, -1):
            view, shape = self._action_view(post, action)
            np.greater_equal(view, floor.reshape(shape), out=tied.reshape(shape))
            np.copyto(arg, action, where=tied)
        return best, arg

    def value_backup(self, values: NDArray[np.float64], gamma: float,
                     out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """
        Return ``max_a Q(s, a)`` for every state, without Q or the policy (value iteration).

        Agent i's actions set its (c_i, sb_i) to (j, 1) for some j or to (c_i, 0), and
        NOOP keeps a pair that is one of these, so the max over all actions is, agent
        by agent, the best active partition against standing by; a max is exact in any
        order, so this equals ``greedy_backup(values, gamma)[0]`` bit for bit.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :param out: array of shape (S,) to write the result into (not ``values``); a
            new one if None.
        :return: new values, shape (S,).
        """
        self._post_values(values, gamma)
        return self._workspace().best_values(np.empty(self.n_states) if out is None else out)

    def stay_probabilities(self) -> NDArray[np.float64]:
        """
        Return ``P(s' = x | x)`` for every post-action state x: no factor of Fig. 2 moves.

        Every factor keeps its digit: A given B' = B, then B and G; a product of the
        diagonal weights of :meth:`_factor_weights`. Built once (one array of S).

        :return: shape (S,).
        """
        if self._stay is None:
            stay = np.ones(self.dims)
            for axis, rows in self._factor_weights(False):
                for v, row in enumerate(rows):
                    keep = (slice(None),) * axis + (v,)
                    stay[keep] *= np.broadcast_to(row[v], self.dims)[keep]
            self._stay = stay.reshape(-1)
        return self._stay

    def split_value_backup(self, values: NDArray[np.float64], gamma: float,
                           out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """
        Return the split backup of :func:`~hrl_search_core.solvers.split_backup`, without Q.

        Chance never changes C or Sb, so s can follow s only through the actions
        that leave every assignment as it is (NOOP, an active agent sent to its own
        partition, a standby agent put on standby): all lead to x = s, and s' = s
        with ``stay(s)`` (:meth:`stay_probabilities`). Their Jacobi value is
        ``V + (U(s) - V) / (1 - gamma stay(s))``; every other action has no
        self-loop, so its Jacobi value is its Q, and the result is
        ``max(value_backup, that value)``.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :param out: array of shape (S,) to write the result into (not ``values``); a
            new one if None.
        :return: new values, shape (S,).
        """
        best = self.value_backup(values, gamma, out)
        if self._gain is None or self._gain[0] != gamma:
            self._gain = (gamma, 1.0 / (1.0 - gamma * self.stay_probabilities()))
        workspace = self._workspace()
        jacobi = workspace.scratch
        np.subtract(workspace.result, values, out=jacobi)
        np.multiply(jacobi, self._gain[1], out=jacobi)
        np.add(jacobi, values, out=jacobi)
        return np.maximum(best, jacobi, out=best)

    def n_transitions(self) -> int:
        """
        Count the (s, a, s') with T > 0, from the factors (nothing is enumerated).

        :return: the number of nonzero transition entries.
        """
        post = self.expect(np.ones(self.n_states), support=True)
        return int(sum(float(self._action_view(post, a)[0].sum())
                       for a in range(self.n_actions)))

    # Sampling

    def _apply_action(self, digits: NDArray[np.int64], actions: NDArray[np.int64]) -> None:
        """Set C and Sb in place from the actions (the deterministic part of T)."""
        p, r = self.n_agents, self.n_partitions
        actions = np.asarray(actions, dtype=np.int64)
        assign = actions < p * r
        agent = np.where(assign, actions // r, actions - p * r)
        for i in range(p):
            mine = assign & (agent == i)
            c_axis, sb_axis = self._c_ax[i], self._sb_ax[i]
            digits[c_axis] = np.where(mine, actions % r, digits[c_axis])
            digits[sb_axis] = np.where(mine, 1, digits[sb_axis])
            digits[sb_axis] = np.where(actions == p * r + i, 0, digits[sb_axis])

    def _sampler_tables(self) -> dict[str, NDArray[np.integer[Any]]]:
        """
        Lookup tables for :meth:`sample_step`, built once.

        A state index splits as ``(cs * 2^p 3^r + ab) * 2^q + g`` with ``cs`` the
        (C, Sb) digits, ``ab = a * 3^r + b`` the A and B digits and ``g`` the G
        digits. Every factor's probability is a function of the context
        ``x = cs' * 2^p 3^r + ab`` (cs' after the action) or, for A, of ``x`` with B
        already moved, so each is tabulated as the threshold its 32-bit uniform
        draw is compared with (:func:`~hrl_search_core.mdp.bit_thresholds`):

        - ``post[cs * A + action]``: cs' after the action, times ``2^p 3^r``;
        - ``reveal[2 j, x]``, ``reveal[2 j + 1, x]``: partition j is revealed below the
          first threshold and revealed friendly below the second (0 once known), and
          ``reveal[2 r + k, x]``: goal k is achieved below it;
        - ``fail[i, x']``: agent i's draw flips a_i below it (P(fail) if it works,
          P(recover) if it has failed).
        """
        if self._tables is not None:
            return self._tables
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        n_a, n_b = 2 ** p, 3 ** r
        n_cs = (2 * r) ** p
        cs_digits = np.stack(np.unravel_index(np.arange(n_cs), (r, 2) * p))
        post = np.empty((n_cs, self.n_actions), dtype=np.int64)
        for action in range(self.n_actions):
            d = cs_digits.copy()
            for i in range(p):
                if action < p * r and action // r == i:
                    d[2 * i], d[2 * i + 1] = action % r, 1
                elif action == p * r + i:
                    d[2 * i + 1] = 0
            post[:, action] = np.ravel_multi_index(tuple(d), (r, 2) * p)
        # The digits of every context x, shape (digits, n_cs, n_a, n_b).
        grid = np.indices((n_cs, n_a, n_b)).reshape(3, -1)
        c, sb = cs_digits[0::2][:, grid[0]], cs_digits[1::2][:, grid[0]]
        a = np.stack(np.unravel_index(grid[1], (2,) * p))
        b = np.stack(np.unravel_index(grid[2], (3,) * r))
        thresholds = []
        for j in range(r):
            disc = np.where(b[j] == UNKNOWN, self._discover_prob(j, a, c, sb), 0.0)
            thresholds += [disc, disc * self.params.p_friendly]
        thresholds += [self._goal_prob(k, a, c, sb) for k in range(q)]
        fail = [np.where(a[i] == 1, self._fail_prob(b[c[i], np.arange(b.shape[1])], sb[i]),
                         self.params.p_recover) for i in range(p)]
        self._tables = {'post': post.reshape(-1) * (n_a * n_b),
                        'reveal': bit_thresholds(np.stack(thresholds)),
                        'fail': bit_thresholds(np.stack(fail))}
        return self._tables

    def sample_step(self, states: NDArray[np.int64], actions: NDArray[np.int64],
                    rng: np.random.Generator) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """
        Sample one transition for each (state, action) pair from the factors of Fig. 2.

        One 32-bit uniform draw per factor (r partitions, p agents, q goals), in
        that order (:func:`~hrl_search_core.mdp.uniform_bits`), each compared with
        a tabulated threshold (:meth:`_sampler_tables`); the digits move by integer
        arithmetic on the mixed radix.

        :param states: shape (N,), state indices.
        :param actions: shape (N,), action indices.
        :param rng: source of randomness.
        :return: (next states, shape (N,); rewards R(s'), shape (N,)).
        """
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        tab = self._sampler_tables()
        n_b, n_ab = 3 ** r, 2 ** p * 3 ** r
        states = np.asarray(states, dtype=np.int64)
        u = uniform_bits(rng, (r + p + q, len(states)))
        # Floor division and masks: np.divmod is several times slower here.
        cs = states // (n_ab << q)
        abg = states - cs * (n_ab << q)
        ab = abg >> q
        x = tab['post'][cs * self.n_actions + np.asarray(actions, dtype=np.int64)] + ab
        thresholds = np.take(tab['reveal'], x, axis=1)
        revealed = u[:r, None] < thresholds[:2 * r].reshape(r, 2, -1)
        moved = x + self._weighted(revealed.reshape(2 * r, -1), self._b_steps)
        flips = u[r:r + p] < np.take(tab['fail'], moved, axis=1)
        a = ab // n_b
        nxt = (moved + ((a ^ self._weighted(flips, self._a_bits)) - a) * n_b) << q
        achieved = u[r + p:] < thresholds[2 * r:]
        nxt |= (abg & ((1 << q) - 1)) | self._weighted(achieved, self._g_bits)
        return nxt, self.reward_table[nxt]

    @staticmethod
    def _weighted(flags: NDArray[np.bool_],
                  weights: NDArray[np.int64]) -> NDArray[np.signedinteger[Any]]:
        """Return ``sum_k weights[k] * flags[k]`` for flags of shape (K, N), in small integers."""
        # Two-byte sums cut the memory traffic of int64 ones; the callers' int64
        # arithmetic widens them as it goes.
        dtype = np.int16 if int(np.abs(weights).sum()) < 2 ** 15 else np.int64
        total: NDArray[np.signedinteger[Any]] = np.zeros(flags.shape[1], dtype=dtype)
        for row, weight in zip(flags, weights.astype(dtype)):
            np.add(total, row * weight, out=total)
        return total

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
        d = self._digits(states)
        self._apply_action(d, np.full(n, action))
        a, b, c = d[self._a_ax], d[self._b_ax], d[self._c_ax]
        g, sb = d[self._g_ax], d[self._sb_ax]
        disc = [self._discover_prob(j, a, c, sb) for j in range(r)]
        goal = [self._goal_prob(k, a, c, sb) for k in range(q)]
        src, dst, prob = [], [], []
        for outcome in itertools.product(*([range(2)] * p + [range(3)] * r + [range(2)] * q)):
            a_n, b_n, g_n = outcome[:p], outcome[p:p + r], outcome[p + r:]
            pr = np.ones(n)
            for j, bj in enumerate(b_n):
                unknown = b[j] == UNKNOWN
                p_unknown = {UNKNOWN: 1.0 - disc[j], FRIENDLY: disc[j] * prm.p_friendly,
                             HOSTILE: disc[j] * (1.0 - prm.p_friendly)}[bj]
                pr *= np.where(unknown, p_unknown, (b[j] == bj).astype(np.float64))
            b_next = np.array(b_n)
            for i, ai in enumerate(a_n):
                fail = self._fail_prob(b_next[c[i]], sb[i])
                alive = np.where(a[i] == 1, 1.0 - fail, prm.p_recover)
                pr *= alive if ai == 1 else 1.0 - alive
            for k, gk in enumerate(g_n):
                achieved = np.where(g[k] == 1, 1.0, goal[k])
                pr *= achieved if gk == 1 else 1.0 - achieved
            keep = pr > 0
            nd = d[:, keep].copy()
            nd[self._a_ax] = np.array(a_n)[:, None]
            nd[self._b_ax] = b_next[:, None]
            if q:
                nd[self._g_ax] = np.array(g_n)[:, None]
            src.append(states[keep])
            dst.append(self._index(nd))
            prob.append(pr[keep])
        return np.concatenate(src), np.concatenate(dst), np.concatenate(prob)

    # FuncEnv-style helpers

    def initial(self, rng: np.random.Generator | None = None) -> int:
        """
        Return the starting state: all working and active, round-robin assignment, all unknown.

        :param rng: unused (the start is deterministic); kept for the FuncEnv signature.
        :return: state index.
        """
        p, r, q = self.n_agents, self.n_partitions, self.n_goals
        return self.encode(LeaderState((1,) * p, (0,) * r, tuple(i % r + 1 for i in range(p)),
                                       (0,) * q, (1,) * p))

    def random_states(self, n: int, rng: np.random.Generator) -> NDArray[np.int64]:
        """
        Draw uniform states, as the paper's leader experiments do.

        :param n: how many.
        :param rng: source of randomness.
        :return: shape (n,), state indices.
        """
        return rng.integers(0, self.n_states, size=n, dtype=np.int64)

    def terminal(self, state: int) -> bool:
        """
        Return False: the leader MDP has no terminal states.

        :param state: state index.
        :return: False.
        """
        return False


class _Workspace:
    """
    Buffers and prepared numpy calls of the factored backup, reused from sweep to sweep.

    At the paper's size a backup is a few dozen numpy calls on 10^4 numbers, so
    building their views and allocating their buffers (page faults) anew each
    sweep would cost as much as the arithmetic. One workspace per model and
    thread (see :meth:`LeaderMDP._workspace`).
    """

    def __init__(self, mdp: LeaderMDP, plan: _Plan) -> None:
        """
        Allocate the buffers and prepare the calls of :meth:`contract` and :meth:`best_values`.

        :param mdp: the model.
        :param plan: its contraction plan (:meth:`LeaderMDP._contraction_plan`).
        """
        size = mdp.n_states
        buffers = (np.empty(size), np.empty(size))
        scratch = np.empty(size)
        self.scratch = scratch
        """Products of :meth:`contract`; free for the caller between contractions."""
        self.inputs = buffers[0].reshape(-1, (2 * mdp.n_partitions) ** mdp.n_agents)
        """W, shape (A-B-G digits, C-Sb digits): the contraction's order; overwritten."""
        self._calls: list[_Call] = []
        for k, factor in enumerate(plan):
            src = buffers[k % 2].reshape(len(factor), -1)
            dst = buffers[(k + 1) % 2].reshape(-1, len(factor))
            for v, (terms, weights) in enumerate(factor):
                self._add_row(src, dst[:, v], terms, weights, scratch)
        self.result = buffers[len(plan) % 2]
        """U of the last :meth:`contract`, shape (S,), in the encoding's order."""
        # Agent-wise max of value_backup: the best active partition (reduce over c_i at
        # sb_i = 1), then against standing by (sb_i = 0); one shared buffer pair.
        active = np.empty(size // (2 * mdp.n_partitions))
        mine = np.empty(size // 2)
        self._agents: list[tuple[tuple[int, ...], NDArray[np.float64], list[_Call]]] = []
        for shape in mdp._view_shapes:
            x, r, y, _, z = shape
            u5 = self.result.reshape(shape)
            best_active = active[:x * y * z].reshape(x, 1, y, 1, z)
            mine5 = mine.reshape(x, r, y, 1, z)
            self._agents.append((shape, mine5, [
                (np.maximum.reduce, (u5[:, :, :, 1:2, :],),
                 {'axis': 1, 'keepdims': True, 'out': best_active}),
                (np.maximum, (u5[:, :, :, 0:1, :], best_active), {'out': mine5})]))

    def _add_row(self, src: NDArray[np.float64], out: NDArray[np.float64], terms: list[int],
                 weights: NDArray[np.float64], scratch: NDArray[np.float64]) -> None:
        """Prepare ``out = sum_u weights[u] src[u]`` over ``terms``, left to right."""
        if not terms:
            self._calls.append((np.copyto, (out, 0.0), {}))
        elif weights.size == 0:
            self._calls.append((np.copyto, (out, src[terms[0]]), {}))
        elif len(terms) == 1:
            self._calls.append((np.multiply, (src[terms[0]], weights[0]), {'out': out}))
        else:
            consecutive = terms == list(range(terms[0], terms[-1] + 1))
            rows = src[terms[0]:terms[-1] + 1] if consecutive else src[terms]
            products = scratch[:rows.size].reshape(rows.shape)
            if consecutive:
                self._calls.append((np.multiply, (rows, weights), {'out': products}))
            else:
                self._calls.append((_take_multiply, (src, terms, weights, products), {}))
            # Explicit adds: np.add.reduce over the leading axis is slower here.
            self._calls.append((np.add, (products[0], products[1]), {'out': out}))
            for extra in products[2:]:
                self._calls.append((np.add, (out, extra), {'out': out}))

    def contract(self) -> NDArray[np.float64]:
        """
        Contract :attr:`inputs` factor by factor, as prepared.

        The factor digits are the last ones of the encoding and are contracted in
        order, each read as the leading axis and written as the trailing one, so
        after the last factor U is in the encoding's own order, with no transpose.
        Each row sums the same products in the same order as
        ``sum_u w[v][u] W[u]`` (multiplying by a 0-d one is exact), so U does not
        depend on the layout, bit for bit.

        :return: U, shape (S,), in the encoding's order; a buffer of this workspace.
        """
        for func, args, kwargs in self._calls:
            func(*args, **kwargs)
        return self.result

    def best_values(self, out: NDArray[np.float64]) -> NDArray[np.float64]:
        """
        Write ``max_a Q`` of the last :meth:`contract` into ``out`` (see ``value_backup``).

        :param out: shape (S,).
        :return: out.
        """
        for k, (shape, mine, calls) in enumerate(self._agents):
            for func, args, kwargs in calls:
                func(*args, **kwargs)
            view = out.reshape(shape)
            if k == 0:
                np.copyto(view, mine)
            else:
                np.maximum(view, mine, out=view)
        return out


def _take_multiply(src: NDArray[np.float64], terms: list[int], weights: NDArray[np.float64],
                   out: NDArray[np.float64]) -> None:
    """Multiply the rows ``terms`` of ``src`` by ``weights`` into ``out``."""
    np.multiply(np.take(src, terms, axis=0), weights, out=out)
