"""
The member robot's decision state: folds observations into a member MDP state and picks moves.

Pure code for the member node: the node turns messages into a
:class:`MemberObservation`, calls :meth:`MemberAgent.observe`, and sends the
move :meth:`MemberAgent.select_move` returns; after the sim has executed it the
node calls :meth:`MemberAgent.moved`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from dataclasses import replace

from hrl_search_core.building import BlockId
from hrl_search_core.mdp import tie_floor
from hrl_search_core.member import MemberMDP
from hrl_search_core.member import MemberState
from hrl_search_core.vocabulary import BlockStatus, Move
import numpy as np
from numpy.typing import NDArray

STAY = int(Move.STAY) - 1
"""Action index of Stay (paper's action 5)."""


def preferred_action(q_values: NDArray[np.float64]) -> int:
    """
    Return the greedy action, preferring Stay, then the lowest index, among ties.

    Reward (6) pays nothing for moving, so many actions tie exactly (a move
    into a wall and Stay, or two friendly blocks); the robot then stays, the
    cheapest action. Ties as in :func:`~hrl_search_core.mdp.tie_floor`.

    :param q_values: Q(s, .), shape (5,).
    :return: action index 0..4.
    """
    q = np.asarray(q_values, dtype=np.float64)
    tied = np.flatnonzero(q >= tie_floor(np.asarray(q.max())))
    return STAY if STAY in tied else int(tied[0])


@dataclass(frozen=True)
class MemberObservation:
    """What the member node knows after a camera frame and the latest messages; None = no news."""

    block_status: int | None = None
    """Camera class of the current block: 0 unknown, 1 friendly, 2 hazardous."""
    survivor_seen: bool = False
    """True when the camera saw a survivor in the current block (a goal achieved)."""
    energy_fraction: float | None = None
    """Remaining charge [0, 1], from ``sensor_msgs/BatteryState.percentage``."""
    fault: bool | None = None
    """The robot's own fault diagnosis."""
    companion_partitions: tuple[int, ...] | None = None
    """Partitions (1-based) of the other working members, from the leader's team state."""
    assignment: int | None = None
    """Partition assigned by the leader, 1-based; 0 = none."""


class MemberAgent:
    """
    One robot's member MDP state, kept up to date from observations.

    :param mdp: the member MDP of the building.
    :param start: the robot's start block ``(partition, block)``.
    """

    def __init__(self, mdp: MemberMDP, start: BlockId) -> None:
        """Start with nothing known, full energy, no companion (``MemberMDP.initial_state``)."""
        self.mdp = mdp
        self.state: MemberState = mdp.initial_state(start)
        self.assignment = 0
        """Partition the leader assigned (0 = none)."""

    @property
    def position(self) -> BlockId:
        """Return the block the robot is in, ``(partition, block)``."""
        return (self.state.partition, self.state.block)

    @property
    def index(self) -> int:
        """Return the encoded member state (row of the Q-table)."""
        return self.mdp.encode(self.state)

    def energy_level(self, fraction: float) -> int:
        """
        Return the discrete energy level of a charge fraction.

        :param fraction: charge [0, 1]; clipped.
        :return: ``floor(fraction * (y+1))`` capped at y (0 = low, y = full).
        """
        levels = self.mdp.levels
        return min(int(min(max(fraction, 0.0), 1.0) * levels), levels - 1)

    def observe(self, obs: MemberObservation) -> int:
        """
        Fold one observation into the state.

        The companion status ``cs`` is the robot's own partition when any
        companion shares it (r2 of eq. 6 only asks whether cp == cs), else the
        lowest partition holding a companion, else 0.

        :param obs: the news; None fields keep the current value.
        :return: the encoded state after the observation.
        """
        s = self.state
        status = list(s.block_status)
        if obs.block_status is not None:
            status[s.block - 1] = int(obs.block_status)
        goals = list(s.goals)
        if obs.survivor_seen and 0 in goals:
            likely = self.mdp.goal_likelihood[:, s.partition - 1, s.block - 1]
            open_goals = [k for k, g in enumerate(goals) if not g]
            goals[max(open_goals, key=lambda k: (likely[k], -k))] = 1
        energy = s.energy if obs.energy_fraction is None else self.energy_level(
            obs.energy_fraction)
        fault = s.fault if obs.fault is None else int(obs.fault)
        companion = s.companion
        if obs.companion_partitions is not None:
            others = sorted({p for p in obs.companion_partitions if p > 0})
            companion = s.partition if s.partition in others else (others[0] if others else 0)
        if obs.assignment is not None:
            self.assignment = int(obs.assignment)
        explored = int(s.partition_explored or all(b != BlockStatus.UNKNOWN for b in status))
        self.state = replace(s, partition_explored=explored, goals=tuple(goals), energy=energy,
                             companion=companion, block_status=tuple(status), fault=fault)
        return self.index

    def moved(self, move: Move | int) -> BlockId:
        """
        Record that the robot made a move (Fig. 3); crossing a door forgets Bc and ps.

        The block entered stays unknown until the next camera frame classifies it.

        :param move: the move executed, :class:`Move` (1-5).
        :return: the new position.
        """
        s = self.state
        dest = self.mdp.building.move(self.position, move)
        if dest[0] != s.partition:
            s = replace(s, partition_explored=0, block_status=(BlockStatus.UNKNOWN,) * self.mdp.x)
        self.state = replace(s, partition=dest[0], block=dest[1])
        return dest

    def route_to(self, partition: int) -> Move | None:
        """
        Return the first move of a shortest path into ``partition``, or None if already there.

        :param partition: target partition, 1-based.
        :return: the move, or None when in the partition or when no path exists.
        """
        start = self.position
        if start[0] == partition:
            return None
        first: dict[BlockId, Move] = {start: Move.STAY}
        queue = deque([start])
        while queue:
            here = queue.popleft()
            for move in (Move.LEFT, Move.RIGHT, Move.STRAIGHT, Move.BACK):
                nxt = self.mdp.building.move(here, move)
                if nxt in first:
                    continue
                first[nxt] = move if here == start else first[here]
                if nxt[0] == partition:
                    return first[nxt]
                queue.append(nxt)
        return None

    def select_move(self, q_table: NDArray[np.float64], epsilon: float = 0.0,
                    rng: np.random.Generator | None = None) -> Move:
        """
        Pick the next move: head for the assigned partition, else follow the Q-table.

        :param q_table: Q, shape (S, 5) (or any array indexable by the state index).
        :param epsilon: chance of a uniformly random action (exploration); needs ``rng``.
        :param rng: source of randomness for exploration.
        :return: the move (paper's action = ``int(move)``).
        :raises ValueError: if ``epsilon > 0`` and no ``rng`` is given.
        """
        if self.assignment:
            toward = self.route_to(self.assignment)
            if toward is not None:
                return toward
        if epsilon > 0.0:
            if rng is None:
                raise ValueError('epsilon-greedy selection needs an rng')
            if rng.random() < epsilon:
                return Move(int(rng.integers(len(Move))) + 1)
        return Move(preferred_action(q_table[self.index]) + 1)
