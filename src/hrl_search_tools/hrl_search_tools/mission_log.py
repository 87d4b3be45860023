"""
The mission runner's record of a mission, and its summary: pure, no ROS.

The runner turns what it hears (ground truth, block reports, assignments) into calls on a
:class:`MissionLog`; the log decides when the mission is over and writes the summary.
Ground truth is used here, for evaluation only; no agent sees it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hrl_search_core.building import BlockId, Building


@dataclass(frozen=True)
class Truth:
    """The world's truth at one moment (from /sim/ground_truth)."""

    sim_time_s: float
    step: int
    block_status: dict[BlockId, int]
    """Block -> 1 friendly, 2 hazardous."""
    survivors: frozenset[BlockId]
    positions: dict[str, BlockId]
    alive: dict[str, bool]
    moves: dict[str, int]


@dataclass(frozen=True)
class OrderEvent:
    """An order of the leader, as the demo reports it."""

    robot: str
    sim_time_s: float
    reason: str


@dataclass
class MissionLog:
    """Everything the runner has seen of one mission."""

    building: Building
    truth: Truth | None = None
    tracks: dict[str, list[BlockId]] = field(default_factory=dict)
    believed: dict[BlockId, int] = field(default_factory=dict)
    """Block -> status last reported by any member."""
    found: set[BlockId] = field(default_factory=set)
    """Survivor blocks where a member reported a survivor the truth confirms."""
    frames_classified: int = 0
    frames_correct: int = 0
    standby_events: list[OrderEvent] = field(default_factory=list)
    reassignments: list[OrderEvent] = field(default_factory=list)
    """Orders that moved a robot to another partition: (robot, sim time, partition and why)."""
    killed: set[str] = field(default_factory=set)

    pending: list[tuple[BlockId, int, bool]] = field(default_factory=list)
    """Reports heard before the first truth, scored when it arrives."""

    def on_truth(self, truth: Truth) -> None:
        """Record the latest truth and extend each robot's track."""
        self.truth = truth
        for name, block in truth.positions.items():
            track = self.tracks.setdefault(name, [])
            if not track or track[-1] != block:
                track.append(block)
        pending, self.pending = self.pending, []
        for report in pending:
            self.on_report(*report)

    def on_report(self, block: BlockId, status: int, survivor_seen: bool) -> None:
        """Record one member's block report and score it against the latest truth."""
        if self.truth is None:
            self.pending.append((block, status, survivor_seen))
            return
        self.believed[block] = status
        self.frames_classified += 1
        if self.truth.block_status.get(block) == status:
            self.frames_correct += 1
        if survivor_seen and block in self.truth.survivors:
            self.found.add(block)

    def on_standby(self, robot: str, sim_time_s: float, reason: str) -> None:
        """Record a standby order."""
        self.standby_events.append(OrderEvent(robot, round(sim_time_s, 2), reason))

    def on_reassignment(self, robot: str, sim_time_s: float, partition: int,
                        reason: str) -> None:
        """Record an order that sends a robot to a partition."""
        self.reassignments.append(
            OrderEvent(robot, round(sim_time_s, 2), f'partition {partition}: {reason}'))

    @property
    def robots_lost(self) -> list[str]:
        """Robots destroyed in the world or killed by the runner, in building order."""
        alive = self.truth.alive if self.truth else {}
        return [name for name in self.building.robot_names
                if name in self.killed or not alive.get(name, True)]

    def exit_reason(self) -> str | None:
        """Return why the mission is over, or None while it goes on."""
        if self.truth is None:
            return None
        if len(self.found) == len(self.building.survivors):
            return 'all survivors found'
        if len(self.robots_lost) == len(self.building.robots):
            return 'all robots lost'
        return None

    def summary(self, exit_reason: str, wall_time_s: float, map_png: str) -> dict[str, Any]:
        """Return the mission's summary, the demo's JSON line."""
        truth = self.truth
        return {
            'building': self.building.name,
            'survivors_found': len(self.found),
            'survivors_total': len(self.building.survivors),
            'steps': truth.step if truth else 0,
            'moves': dict(truth.moves) if truth else {},
            'sim_time_s': round(truth.sim_time_s, 2) if truth else 0.0,
            'wall_time_s': round(wall_time_s, 2),
            'robots_lost': self.robots_lost,
            'standby_events': [vars(event) for event in self.standby_events],
            'reassignments': [vars(event) for event in self.reassignments],
            'frames_classified': self.frames_classified,
            'classification_accuracy': (round(self.frames_correct / self.frames_classified, 4)
                                        if self.frames_classified else None),
            'exit_reason': exit_reason,
            'map_png': map_png,
        }
