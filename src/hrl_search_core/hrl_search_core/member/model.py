"""
The member agent's model of the paper's section 3.2: state (4), actions (5), reward (6), Fig. 4.

One member robot searches the partition it is in, block by block. The model is
factored: every state variable has its own small domain and a state is one
integer of a mixed-radix encoding. This module holds the parameters, the states,
the reward and a reference transition; the backup over the whole state space
(about 4.4 million states for the paper's building) is :mod:`.kernel`'s and the
batch sampler :mod:`.sampler`'s, both reading this model's public attributes, and
this module imports neither. Over 400 lines: the docstrings of the paper's model
and its readings are most of it.

Readings of the paper taken here (see ``docs/paper_readings.md`` and ``docs/paper_tables.md``):

- r1 counts *known* blocks (``bc_i >= 1``), after the prose "motivates the
  agent to explore"; the formula's ``bc_i > 1`` would count hazardous blocks
  only. :attr:`MemberParams.explored_threshold` = 2 gives the literal formula.
- r2 = ``cp xor cs`` is read as the truth value ``cp != cs``: a reward for not
  sharing the partition with a companion (``cs = 0`` means no companion).
- r5 = ``1 - f`` (prose: "maximised if there is no fault"), not ``f``.
- Energy level 0 is "low", not "empty" (prose: "low, medium or full"), so a
  robot at level 0 can still move; the paper's cases A, B, C, E do.
- ``Bc`` is the status of the *current* partition's blocks. Crossing through a
  door into another partition resets ``Bc`` to all-unknown and ``ps`` to 0
  before the block entered is observed (Table 9, case D: ``0000001`` after
  moving to partition 2).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from hrl_search_core.building import Building
from hrl_search_core.mdp import ModelTooLarge, ravel, unravel
from hrl_search_core.vocabulary import BlockStatus, Move
import numpy as np
from numpy.typing import NDArray

# The block status digits bc_j of vocabulary.BlockStatus as plain ints: numpy takes an
# IntEnum as a strong int64, which would widen the small-integer arrays it meets.
_UNKNOWN, _FRIENDLY, _HAZARDOUS = (s.value for s in BlockStatus)

N_ACTIONS = len(Move)

MAX_MEMBER_STATES = 60_000_000
"""Above this a member model is refused before anything state-sized is allocated: its Q is
2.4 GB and solving it needs about three more state-sized arrays (three partitions of 8
blocks and two goals are 30 million states; of 9 blocks, 102 million)."""


class MemberModelTooLarge(ModelTooLarge):
    """A member model would exceed :data:`MAX_MEMBER_STATES`; one line why."""


@dataclass(frozen=True)
class MemberParams:
    """
    Weights of reward (6) and probabilities of the Bayesian network of Fig. 4.

    The paper gives only orders of magnitude for the weights ("alpha_1 a large
    positive number", "e.g. 100" for alpha_2, "e.g. 1000" for alpha_5, alpha_3
    "lower" when exploration matters more than fuel) and no probabilities at
    all ("this paper does not discuss the methods of obtaining the
    probabilities"); every default below is ours and is named as such.
    """

    alpha_1: float = 200.0
    """
    Weight of r1, explored blocks plus the explored-partition bonus (paper: large).

    The paper: "alpha_1 is taken to be a large positive number so that exploration can be
    increased". It must outweigh the expected cost of a fault (alpha_5 times the fault
    risk of entering an unknown block) or the robot never leaves its start block: with
    10 the greedy policy stays put everywhere; 200 explores every block of a partition.
    """
    alpha_2: float = 100.0
    """Weight of r2, not sharing the partition with a companion (paper: e.g. 100)."""
    alpha_3: float = 10.0
    """Weight of r3, the energy level (paper: lower than alpha_2 when exploring matters)."""
    alpha_4: float = 100.0
    """Weight of r4, not standing in a hazardous block (paper: no value; ours)."""
    alpha_5: float = 1000.0
    """Weight of r5, no fault (paper: e.g. 1000)."""
    beta_1: float = 5.0
    """Bonus inside r1 for an explored partition, ``beta_1 * ps``; in (0, inf)."""
    fault_probability_hazardous: float = 0.3
    """Probability that a fault-free robot gets a fault in one step in a hazardous block."""
    fault_probability_friendly: float = 0.01
    """Probability that a fault-free robot gets a fault in one step in a friendly block."""
    fault_probability_unknown: float = 0.1
    """Fault probability per step in a block whose status stays unknown (camera missed it)."""
    hazard_prior: float = 0.25
    """Probability that an unknown block turns out hazardous when it is observed."""
    observe_probability: float = 1.0
    """Probability that the camera classifies an unknown block when the robot is in it."""
    goal_probability: float = 0.9
    """Probability per step of achieving a goal while in a block where that goal is likely."""
    goal_likelihood: tuple[tuple[tuple[float, ...], ...], ...] | None = None
    """
    Per goal, partition and block, in [0, 1]: where each goal is likely.

    Shape (q, r, x) as nested tuples; the chance per step of achieving goal k in
    block (p, b) is ``goal_probability * goal_likelihood[k][p-1][b-1]``. ``None``
    takes the building's goal priors (``Building.goal_priors``, never the true
    survivors): the likelihood of goal k in a block is its prior there, and q is
    the number of goals.
    """
    energy_levels: int = 3
    """Number of discrete energy levels y + 1 (0 = low ... y = full); the paper has 3."""
    energy_cost: tuple[int, int, int, int, int] = (1, 1, 1, 1, 0)
    """Energy levels used by Left, Right, Straight, Back, Stay (deterministic, Stay cheaper)."""
    explored_threshold: int = 1
    """r1 counts blocks with ``bc_i >= explored_threshold``: 1 known (prose), 2 the formula."""

    def __post_init__(self) -> None:
        """
        Check every field.

        :raises ValueError: naming the first field out of range.
        """
        for name in ('alpha_1', 'alpha_2', 'alpha_3', 'alpha_4', 'alpha_5'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'{name} must be a finite number >= 0, got {value}')
        if not (math.isfinite(self.beta_1) and self.beta_1 > 0.0):
            raise ValueError(f'beta_1 must be a finite number > 0 (eq. 6), got {self.beta_1}')
        for name in ('fault_probability_hazardous', 'fault_probability_friendly',
                     'fault_probability_unknown', 'hazard_prior', 'observe_probability',
                     'goal_probability'):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f'{name} must be a probability in [0, 1], got {value}')
        if self.goal_likelihood is not None:
            for k, per_goal in enumerate(self.goal_likelihood):
                for row in per_goal:
                    if any(not 0.0 <= v <= 1.0 for v in row):
                        raise ValueError(f'goal_likelihood[{k}] must hold values in [0, 1]')
        if isinstance(self.energy_levels, bool) or self.energy_levels < 1:
            raise ValueError(f'energy_levels must be an integer >= 1, got {self.energy_levels}')
        if len(self.energy_cost) != N_ACTIONS or any(
                int(c) != c or c < 0 for c in self.energy_cost):
            raise ValueError('energy_cost must give 5 integer levels >= 0 '
                             f'(Left, Right, Straight, Back, Stay), got {self.energy_cost}')
        if self.explored_threshold not in (1, 2):
            raise ValueError('explored_threshold must be 1 (known blocks) or 2 (hazardous '
                             f'blocks), got {self.explored_threshold}')


@dataclass(frozen=True)
class MemberState:
    """
    One member state of eq. (4), with readable names; values as in the paper's Table 7.

    Partitions and blocks are 1-based as in the building file; ``goals`` and
    ``block_status`` list goal 1 / block 1 first.
    """

    partition_explored: int
    """``ps``: 1 when every block of the current partition is known, else 0."""
    partition: int
    """``cp``: the partition the robot is in, 1..r."""
    goals: tuple[int, ...]
    """``G``: per goal, 1 achieved, 0 not yet; length q."""
    energy: int
    """``energy``: level 0 (low) .. y (full)."""
    companion: int
    """``cs``: partition of a companion, 1..r, or 0 when no companion is reported."""
    block: int
    """``block``: the block the robot is in, 1..x, within ``partition``."""
    block_status: tuple[int, ...]
    """``Bc``: per block of the current partition, 0 unknown, 1 friendly, 2 hazardous."""
    fault: int
    """``f``: 1 when the robot has a physical or logical fault, else 0."""

    def paper_row(self) -> str:
        """
        Return the state as a row of the paper's Tables 7-9.

        :return: e.g. ``'0 1 00 0 0 1 1111211 1'`` (ps cp G energy cs block Bc f).
        """
        return ' '.join([str(self.partition_explored), str(self.partition),
                         ''.join(map(str, self.goals)), str(self.energy), str(self.companion),
                         str(self.block), ''.join(map(str, self.block_status)), str(self.fault)])

    @classmethod
    def from_paper_row(cls, row: str) -> MemberState:
        """
        Parse a row of the paper's Tables 7-9, the inverse of :meth:`paper_row`.

        :param row: eight fields separated by blanks: ps cp G energy cs block Bc f.
        :return: the state (not checked against a building; :meth:`MemberMDP.encode` does).
        :raises ValueError: if the row does not have eight numeric fields.
        """
        fields = row.split()
        if len(fields) != 8 or not all(f.isdigit() for f in fields):
            raise ValueError(f'a member state row needs 8 numeric fields, got {row!r}')
        ps, cp, goals, energy, cs, block, status, fault = fields
        return cls(int(ps), int(cp), tuple(int(c) for c in goals), int(energy), int(cs),
                   int(block), tuple(int(c) for c in status), int(fault))


class MemberModel:
    """
    The member agent's MDP of section 3.2 on a building's block graph.

    ## Description

    One member robot moves between the blocks of a building (Fig. 3), learns the
    status of each block of its current partition by entering it, may get a
    fault (likely in hazardous blocks, Fig. 4), uses energy as it moves, and may
    achieve goals (find survivors) in blocks where they are likely. Companions
    (other members) are reported by the leader and do not move in this model.

    ## Action Space

    Five discrete actions, eq. (5); index ``a`` is the paper's action ``a + 1``:

    - 0: Left (paper 1)
    - 1: Right (paper 2)
    - 2: Straight (paper 3)
    - 3: Back (paper 4)
    - 4: Stay (paper 5)

    Moves follow :meth:`Building.move` (Fig. 3): Back from 5 and 6 reaches 7,
    a move into a wall leaves the robot in place, and a door joins two
    partitions (the paper's blocks 7). Every action uses ``energy_cost[a]``
    levels, deterministically, down to level 0 (low), which still moves.

    ## Observation Space

    ``S = 2 * r * 2**q * (y+1) * (r+1) * x * 3**x * 2`` states (4,408,992 for
    the paper's building: r = 2 partitions, x = 7 blocks, q = 2 goals, y = 2),
    encoded in the order of eq. (4), most significant first::

        index = ((((((ps * r + (cp-1)) * 2**q + G) * (y+1) + energy)
                  * (r+1) + cs) * x + (block-1)) * 3**x + Bc) * 2 + f
        G  = sum_k g_k * 2**(q-k),   k = 1..q   (goal 1 is the top bit)
        Bc = sum_j bc_j * 3**(x-j),  j = 1..x   (so '1111211' reads as base 3)

    ## Rewards

    Eq. (6), ``R(s) = sum_i alpha_i r_i`` with ``r1 = #{j: bc_j >= 1} + beta_1 ps``,
    ``r2 = [cp != cs]``, ``r3 = energy``, ``r4 = [bc_block != 2]``,
    ``r5 = 1 - f`` (readings in the module docstring). The reward of a step is
    the reward of the state it reaches, ``R(s, a) = E[R(s') | s, a]``: the same
    greedy policy as ``R(s)`` at the start of the step, but the step that enters
    a hazardous block is the one that pays for it.

    ## Transitions (Fig. 4)

    The move and the energy are deterministic. Crossing to another partition
    resets ``Bc`` to unknown and ``ps`` to 0. Then, independently given the
    block entered: an unknown block is observed with ``observe_probability``
    (hazardous with ``hazard_prior``, else friendly); a fault-free robot gets a
    fault with the probability for the (observed) status of its block, and a
    fault stays; each unachieved goal is achieved with
    ``goal_probability * goal_likelihood[k]`` of that block; and ``ps``
    becomes 1 (and stays 1 in the partition) once every block is known.

    ## Starting State

    :meth:`initial_state`: the robot's start block (by default the first robot's of
    the building file), full energy, nothing known, no goal achieved, no fault, no
    companion.

    ## Termination

    None: a fault is absorbing but the robot still acts, and the paper's member
    model has no goal state. Episodes are truncated by the caller.
    """

    def __init__(self, building: Building, params: MemberParams | None = None) -> None:
        """
        Build the model for one building.

        :param building: the checked building (partitions, blocks, doors, survivors).
        :param params: weights and probabilities; ``None`` takes the defaults.
        :raises ValueError: if ``params.goal_likelihood`` does not have shape (q, r, x).
        """
        self.building = building
        self.params = params if params is not None else MemberParams()
        p = self.params
        self.r = building.n_partitions
        self.x = building.blocks_per_partition
        self.levels = p.energy_levels
        self.goal_likelihood = self._goal_likelihood()
        self.q = self.goal_likelihood.shape[0]
        self.n_goal_codes = 2 ** self.q
        self.n_status_codes = 3 ** self.x
        self.shape: tuple[int, ...] = (2, self.r, self.n_goal_codes, self.levels, self.r + 1,
                                       self.x, self.n_status_codes, 2)
        """Radices of the eight factors of eq. (4), with G and Bc as one digit each."""
        self._n_states = int(np.prod(self.shape, dtype=np.int64))

        # Tables over the block-status code Bc (3**x entries) and (block, Bc).
        codes = np.arange(self.n_status_codes)
        self.pow3 = 3 ** np.arange(self.x - 1, -1, -1)
        self.status_digits = ((codes[:, None] // self.pow3[None, :]) % 3).astype(np.int8)
        self.all_known: NDArray[np.bool_] = np.all(self.status_digits > 0, axis=1)
        self.explored_count = (self.status_digits >= p.explored_threshold).sum(axis=1)
        self.status_at = np.ascontiguousarray(self.status_digits.T)
        # A partition smaller than x: its digits past its own blocks are padding, known
        # friendly from the start (``entry_codes``) and counted by no r1 (``padding``);
        # no move reaches them.
        sizes = [building.partition_size(j) for j in range(1, self.r + 1)]
        self.padding = np.array([self.x - n for n in sizes], dtype=np.int64)
        """Padding digits per partition (0-based index); 0 for every partition of x blocks."""
        self.entry_codes = np.array([int(sum(_FRIENDLY * self.pow3[n:])) for n in sizes],
                                    dtype=np.int64)
        """Bc on entering each partition: its blocks unknown, its padding friendly."""
        self.fault_by_status = np.array([p.fault_probability_unknown,
                                         p.fault_probability_friendly,
                                         p.fault_probability_hazardous])

        # The deterministic part of a step: where each action leads from (cp, block).
        self.dest_partition = np.empty((self.r, self.x, N_ACTIONS), dtype=np.int64)
        self.dest_block = np.empty((self.r, self.x, N_ACTIONS), dtype=np.int64)
        for cp in range(self.r):
            for block in range(self.x):
                for a, move in enumerate(Move):
                    here = (cp + 1, block + 1)
                    # A padding block is never reached; its moves stay.
                    dest = building.move(here, move) if here in building.cells else here
                    self.dest_partition[cp, block, a] = dest[0] - 1
                    self.dest_block[cp, block, a] = dest[1] - 1
        self.energy_cost = np.array(p.energy_cost, dtype=np.int64)
        self._rewards: NDArray[np.float64] | None = None

    def _goal_likelihood(self) -> NDArray[np.float64]:
        given = self.params.goal_likelihood
        if given is None:
            # The team's priors, never the true survivors: P(goal k in block (p, b)).
            likelihood = np.zeros((self.building.n_goals, self.r, self.x))
            for k in range(self.building.n_goals):
                for (partition, block) in self.building.blocks:
                    likelihood[k, partition - 1, block - 1] = self.building.goal_prior(
                        k, (partition, block))
            return likelihood
        likelihood = np.asarray(given, dtype=np.float64)
        if likelihood.ndim != 3 or likelihood.shape[1:] != (self.r, self.x):
            raise ValueError(f'goal_likelihood must have shape (q, {self.r}, {self.x}) for '
                             f'building {self.building.name!r}, got {likelihood.shape}')
        return likelihood

    @property
    def n_states(self) -> int:
        """Return the number of states S (4,408,992 for the paper's building)."""
        return self._n_states

    def check_size(self) -> None:
        """
        Refuse a model above :data:`MAX_MEMBER_STATES`, before its tables are allocated.

        Building the model allocates nothing state-sized (a baseline's members, which need
        no table, still run); solving it or reading its Q does.

        :raises MemberModelTooLarge: naming the building, the count, the limit and the way out.
        """
        if self._n_states > MAX_MEMBER_STATES:
            raise MemberModelTooLarge(
                f'building {self.building.name!r}: the member MDP has {self._n_states:,} '
                f'states ({self.r} partitions of up to {self.x} blocks: 3^{self.x} block '
                f'statuses), above the limit of {MAX_MEMBER_STATES:,} (its Q-table would '
                f'need {self._n_states * N_ACTIONS * 8 / 1e9:.1f} GB); split the partitions '
                'of more blocks into smaller ones')

    @property
    def n_actions(self) -> int:
        """Return the number of actions A = 5 (eq. 5)."""
        return N_ACTIONS

    def action_name(self, action: int) -> str:
        """
        Name an action with the paper's 1-based number.

        :param action: 0..4.
        :return: e.g. ``'2 (Right)'``.
        :raises ValueError: if the index is out of range.
        """
        if not 0 <= action < N_ACTIONS:
            raise ValueError(f'action {action} outside 0..{N_ACTIONS - 1}')
        return f'{action + 1} ({Move(action + 1).name.capitalize()})'

    # Encoding ----------------------------------------------------------------

    def encode(self, state: MemberState) -> int:
        """
        Return the flat index of a state (formula in the class docstring).

        :param state: a state of this building's model.
        :return: index in ``0..n_states-1``.
        :raises ValueError: naming the variable that is out of range.
        """
        checks = (
            ('partition_explored', state.partition_explored, 0, 1),
            ('partition', state.partition, 1, self.r),
            ('energy', state.energy, 0, self.levels - 1),
            ('companion', state.companion, 0, self.r),
            ('block', state.block, 1, self.x),
            ('fault', state.fault, 0, 1),
        )
        for name, value, low, high in checks:
            if not low <= value <= high:
                raise ValueError(f'{name} must be in {low}..{high}, got {value}')
        if len(state.goals) != self.q or any(g not in (0, 1) for g in state.goals):
            raise ValueError(f'goals must be {self.q} values in {{0, 1}}, got {state.goals}')
        if len(state.block_status) != self.x or any(b not in (0, 1, 2)
                                                    for b in state.block_status):
            raise ValueError(f'block_status must be {self.x} values in {{0, 1, 2}}, '
                             f'got {state.block_status}')
        goal_code = sum(g << (self.q - 1 - k) for k, g in enumerate(state.goals))
        status_code = sum(int(b) * int(w) for b, w in zip(state.block_status, self.pow3))
        digits = (state.partition_explored, state.partition - 1, goal_code, state.energy,
                  state.companion, state.block - 1, status_code, state.fault)
        return int(ravel(digits, self.shape))

    def decode(self, index: int) -> MemberState:
        """
        Return the state of a flat index, the inverse of :meth:`encode`.

        :param index: in ``0..n_states-1``.
        :raises ValueError: if the index is out of range.
        """
        if not 0 <= index < self._n_states:
            raise ValueError(f'state index must be in 0..{self._n_states - 1}, got {index}')
        ps, cp, goal_code, energy, cs, block, status_code, fault = (
            int(d) for d in unravel(index, self.shape))
        goals = tuple((goal_code >> (self.q - 1 - k)) & 1 for k in range(self.q))
        status = tuple(int(d) for d in self.status_digits[status_code])
        return MemberState(ps, cp + 1, goals, energy, cs, block + 1, status, fault)

    def initial_state(self, start: tuple[int, int] | None = None,
                      companion: int = 0) -> MemberState:
        """
        Return the starting state of a robot in block ``start``.

        :param start: ``(partition, block)``, 1-based, e.g. a robot's start in the building
            file; None takes the building's first robot's.
        :param companion: ``cs``, 0 (none) or a companion's partition.
        :return: nothing known, no goal, full energy, no fault.
        """
        if start is None:
            start = self.building.robots[0].start
        return MemberState(0, start[0], (0,) * self.q, self.levels - 1, companion, start[1],
                           self.entry_status(start[0]), 0)

    def entry_status(self, partition: int) -> tuple[int, ...]:
        """Return Bc on entering ``partition`` (1-based): its blocks unknown, padding friendly."""
        return tuple(int(d) for d in self.status_digits[self.entry_codes[partition - 1]])

    # Rewards -----------------------------------------------------------------

    def reward_terms(self, state: MemberState) -> tuple[float, float, float, float, float]:
        """
        Return the five unweighted terms r1..r5 of eq. (6) for one state.

        :return: ``(r1, r2, r3, r4, r5)``; ``R(s) = sum alpha_i r_i``.
        """
        p = self.params
        status = state.block_status
        r1 = (sum(b >= p.explored_threshold for b in status)
              - int(self.padding[state.partition - 1]) + p.beta_1 * state.partition_explored)
        r2 = float(state.partition != state.companion)
        r3 = float(state.energy)
        r4 = float(status[state.block - 1] != _HAZARDOUS)
        r5 = float(1 - state.fault)
        return float(r1), r2, r3, r4, r5

    def state_reward(self, state: MemberState) -> float:
        """Return ``R(s)`` of eq. (6) for one state."""
        p = self.params
        weights = (p.alpha_1, p.alpha_2, p.alpha_3, p.alpha_4, p.alpha_5)
        return float(sum(w * t for w, t in zip(weights, self.reward_terms(state))))

    def reward_of_digits(self, ps: NDArray[np.int64], cp: NDArray[np.int64],
                         energy: NDArray[np.int64], cs: NDArray[np.int64],
                         block: NDArray[np.int64], status_code: NDArray[np.int64],
                         fault: NDArray[np.int64]) -> NDArray[np.float64]:
        """Return R(s) of eq. (6) from digit arrays (any broadcastable shapes)."""
        p = self.params
        return (p.alpha_1 * (self.explored_count[status_code] - self.padding[cp]
                             + p.beta_1 * ps)
                + p.alpha_2 * (cp + 1 != cs)
                + p.alpha_3 * energy
                + p.alpha_4 * (self.status_at[block, status_code] != _HAZARDOUS)
                + p.alpha_5 * (1 - fault))

    def state_rewards(self) -> NDArray[np.float64]:
        """
        Return ``R(s)`` of eq. (6) for every state, computed once and kept.

        :return: shape (S,), float64 (35 MB for the paper's building).
        """
        if self._rewards is None:
            ps, cp, _, energy, cs, block, status, fault = np.ix_(
                *(np.arange(n) for n in self.shape))
            rewards = self.reward_of_digits(ps, cp, energy, cs, block, status, fault)
            self._rewards = np.ascontiguousarray(
                np.broadcast_to(rewards, self.shape), dtype=np.float64).reshape(-1)
        return self._rewards

    # Transitions (the reference; the fast backup is the kernel's) ------------

    def transition(self, state: MemberState, action: int) -> list[tuple[MemberState, float]]:
        """
        Return the distribution of next states, enumerated outcome by outcome (Fig. 4).

        A plain reference implementation, for tests, documentation and small
        checks; the solvers use the vectorised :meth:`q_backup`.

        :param state: the current state.
        :param action: 0..4 (paper's action 1..5).
        :return: ``[(next state, probability), ...]``, distinct states, probabilities summing to 1.
        """
        p = self.params
        here = (state.partition - 1, state.block - 1)
        cp = int(self.dest_partition[here][action]) + 1
        block = int(self.dest_block[here][action]) + 1
        energy = max(state.energy - p.energy_cost[action], 0)
        status = list(state.block_status)
        ps = state.partition_explored
        if cp != state.partition:
            status = list(self.entry_status(cp))
            ps = 0
        reveal: list[tuple[int, float]] = [(status[block - 1], 1.0)]
        if status[block - 1] == _UNKNOWN:
            o, h = p.observe_probability, p.hazard_prior
            reveal = [(_UNKNOWN, 1.0 - o), (_FRIENDLY, o * (1.0 - h)), (_HAZARDOUS, o * h)]
        goal_branches: list[list[tuple[int, float]]] = []
        for k, g in enumerate(state.goals):
            chance = p.goal_probability * self.goal_likelihood[k, cp - 1, block - 1]
            goal_branches.append([(1, 1.0)] if g else [(0, 1.0 - chance), (1, chance)])
        outcomes: dict[MemberState, float] = {}
        for seen, p_seen in reveal:
            new_status = status.copy()
            new_status[block - 1] = seen
            new_ps = 1 if ps or all(b != _UNKNOWN for b in new_status) else 0
            p_fault = 1.0 if state.fault else float(self.fault_by_status[seen])
            for fault, p_f in ((0, 1.0 - p_fault), (1, p_fault)):
                goal_sets: list[tuple[tuple[int, ...], float]] = [((), 1.0)]
                for branch in goal_branches:
                    goal_sets = [(g + (v,), pg * pv) for g, pg in goal_sets for v, pv in branch]
                for goals, p_g in goal_sets:
                    prob = p_seen * p_f * p_g
                    if prob <= 0.0:
                        continue
                    nxt = MemberState(new_ps, cp, goals, energy, state.companion, block,
                                      tuple(new_status), fault)
                    outcomes[nxt] = outcomes.get(nxt, 0.0) + prob
        return list(outcomes.items())
