"""
The mission runner's record of a mission, and its summary: pure, no ROS.

The runner turns what it hears (ground truth, block reports, assignments) into calls on a
:class:`MissionLog`; the log decides when the mission is over and writes the summary.
Ground truth is used here, for evaluation only; no agent sees it.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from hrl_search_core.building import BlockId, Building

UNKNOWN = 0
FRIENDLY = 1
HAZARDOUS = 2
STATUSES = (UNKNOWN, FRIENDLY, HAZARDOUS)


class BadTruth(ValueError):
    """A ground-truth message that does not fit the building; dropped and counted."""


def make_truth(building: Building, sim_time_s: float, step: int,
               block_partition: Sequence[int], block_number: Sequence[int],
               block_status: Sequence[int], survivor_present: Sequence[bool],
               robot_names: Sequence[str], robot_partition: Sequence[int],
               robot_block: Sequence[int], robot_alive: Sequence[bool],
               robot_moves: Sequence[int]) -> Truth:
    """
    Check the fields of a ``/sim/ground_truth`` message against the building; return its Truth.

    :raises BadTruth: naming the first field that does not fit (lengths that differ, a
        block or robot the building does not have, a status outside 0..2).
    """
    blocks = list(zip((int(p) for p in block_partition), (int(b) for b in block_number)))
    if not len(blocks) == len(block_partition) == len(block_number) == len(block_status) \
            == len(survivor_present):
        raise BadTruth('block fields have different lengths')
    for block, status in zip(blocks, block_status):
        if block not in building.cells:
            raise BadTruth(f'block {block} is not in building {building.name!r}')
        if int(status) not in STATUSES:
            raise BadTruth(f'block {block} has status {int(status)}, not one of 0, 1, 2')
    names = list(robot_names)
    if not len(names) == len(robot_partition) == len(robot_block) == len(robot_alive) \
            == len(robot_moves):
        raise BadTruth('robot fields have different lengths')
    positions = {}
    for name, p, b in zip(names, robot_partition, robot_block):
        if name not in building.robot_names:
            raise BadTruth(f'robot {name!r} is not in building {building.name!r}')
        if (int(p), int(b)) not in building.cells:
            raise BadTruth(f'robot {name} is in block {(int(p), int(b))}, not in the building')
        positions[name] = (int(p), int(b))
    return Truth(
        sim_time_s=sim_time_s, step=int(step),
        block_status={b: int(s) for b, s in zip(blocks, block_status)},
        survivors=frozenset(b for b, s in zip(blocks, survivor_present) if s),
        positions=positions, alive={n: bool(a) for n, a in zip(names, robot_alive)},
        moves={n: int(m) for n, m in zip(names, robot_moves)})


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
    orders: Counter[str] = field(default_factory=Counter)
    """Orders heard, by source (``policy``, ``rule-heartbeat``, ...; see team.order_source)."""
    standby: set[str] = field(default_factory=set)
    """Robots whose last order was standby."""
    last_order: str = ''
    """The last order heard, as the status line shows it."""
    dropped: Counter[str] = field(default_factory=Counter)
    """Messages dropped as malformed, by kind (``ground_truth``, ``block_status``)."""

    pending: list[tuple[BlockId, int, bool, float]] = field(default_factory=list)
    """Reports heard before the first truth, scored when it arrives."""
    events: list[tuple[float, str]] = field(default_factory=list)
    """(sim time, what happened): arrivals, fire, losses, finds and orders, as heard."""
    last_found_s: float | None = None
    """The stamp of the report of the last survivor found (its frame's sim time) [s]."""

    def _event(self, sim_time_s: float, text: str) -> None:
        self.events.append((round(sim_time_s, 2), text))

    def on_truth(self, truth: Truth) -> None:
        """Record the latest truth, extend each robot's track, note what changed."""
        before, self.truth = self.truth, truth
        for name, block in truth.positions.items():
            track = self.tracks.setdefault(name, [])
            if not track or track[-1] != block:
                track.append(block)
                self._event(truth.sim_time_s, f'{name} in block {block[0]}.{block[1]}')
        for block, status in truth.block_status.items():
            if status == HAZARDOUS and (before is None
                                        or before.block_status.get(block) != status):
                self._event(truth.sim_time_s, f'fire in block {block[0]}.{block[1]}')
        for name, alive in truth.alive.items():
            if not alive and (before is None or before.alive.get(name, True)):
                self._event(truth.sim_time_s, f'{name} destroyed')
        pending, self.pending = self.pending, []
        for report in pending:
            self.on_report(*report)

    def on_report(self, block: BlockId, status: int, survivor_seen: bool,
                  stamp_s: float) -> None:
        """
        Record one member's block report and score it against the latest truth.

        :param stamp_s: the report's stamp, the sim time of the frame it classified [s]: a
            find happened then (the truth is sent on changes only, so its time can be older).
        """
        if block not in self.building.cells or status not in STATUSES:
            self.dropped['block_status'] += 1
            return
        if self.truth is None:
            self.pending.append((block, status, survivor_seen, stamp_s))
            return
        self.believed[block] = status
        self.frames_classified += 1
        if self.truth.block_status.get(block) == status:
            self.frames_correct += 1
        if survivor_seen and block in self.truth.survivors and block not in self.found:
            self.found.add(block)
            self.last_found_s = max(stamp_s, self.last_found_s or 0.0)
            self._event(stamp_s, f'survivor found in block {block[0]}.{block[1]}')

    def on_order(self, robot: str, sim_time_s: float, source: str, detail: str,
                 standby: bool, partition: int) -> None:
        """
        Record one order of the leader: its source, and the robot's standing.

        Standby orders go to ``standby_events``; every other order but a robot's first
        (``rule-initial``) goes to ``reassignments``.
        """
        if robot not in self.building.robot_names:
            self.dropped['assignment'] += 1
            return
        self.orders[source] += 1
        reason = f'{source}: {detail}'
        self._event(sim_time_s, f'order {robot} ' + (
            'standby' if standby else f'partition {partition}') + f' ({source})')
        if standby:
            self.standby.add(robot)
            self.standby_events.append(OrderEvent(robot, round(sim_time_s, 2), reason))
            self.last_order = f'{robot} standby ({source})'
            return
        self.standby.discard(robot)
        self.last_order = f'{robot} -> partition {partition} ({source})'
        if source != 'rule-initial':
            self.reassignments.append(
                OrderEvent(robot, round(sim_time_s, 2), f'partition {partition}: {reason}'))

    def orders_by_source(self) -> dict[str, float]:
        """Return the share of the leader's orders per source, sorted by source."""
        total = sum(self.orders.values())
        return {source: round(n / total, 3) for source, n in sorted(self.orders.items())}

    def status_line(self, sim_time_s: float) -> str:
        """
        Return the one-line status of the mission so far, for the demo's live display.

        :param sim_time_s: current sim time [s].
        :return: e.g. ``sim 42.0 s | survivors 1/2 | robots 2 working, 0 standby, 1 lost |
            last order: member_3 -> partition 1 (policy)``.
        """
        lost = set(self.robots_lost)
        standby = len(self.standby - lost)
        working = len(self.building.robots) - len(lost) - standby
        return (f'sim {sim_time_s:5.1f} s | survivors {len(self.found)}/'
                f'{len(self.building.survivors)} | robots {working} working, {standby} '
                f'standby, {len(lost)} lost | last order: {self.last_order or "none yet"}')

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

    def event_lines(self) -> list[str]:
        """Return the events by sim time (then text), each ``<sim time> s: <what>``."""
        return [f'{t:.2f} s: {text}' for t, text in sorted(self.events)]

    def summary(self, exit_reason: str, wall_time_s: float, map_png: str) -> dict[str, Any]:
        """Return the mission's summary, the demo's JSON line."""
        truth = self.truth
        end_s = (self.last_found_s if exit_reason == 'all survivors found'
                 and self.last_found_s is not None else truth.sim_time_s if truth else 0.0)
        return {
            'building': self.building.name,
            'survivors_found': len(self.found),
            'survivors_total': len(self.building.survivors),
            'steps': truth.step if truth else 0,
            'moves': dict(truth.moves) if truth else {},
            'sim_time_s': round(end_s, 2),
            'wall_time_s': round(wall_time_s, 2),
            'robots_lost': self.robots_lost,
            'standby_events': [vars(event) for event in self.standby_events],
            'reassignments': [vars(event) for event in self.reassignments],
            'orders_by_source': self.orders_by_source(),
            'orders_total': sum(self.orders.values()),
            'frames_classified': self.frames_classified,
            'classification_accuracy': (round(self.frames_correct / self.frames_classified, 4)
                                        if self.frames_classified else None),
            'exit_reason': exit_reason,
            'dropped_messages': dict(sorted(self.dropped.items())),
            'events': self.event_lines(),
            'map_png': map_png,
        }
