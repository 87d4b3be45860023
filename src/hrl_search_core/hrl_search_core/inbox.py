"""
Inputs used by their stamps, not by when they came: how a seed's mission repeats.

The team's nodes run in separate processes and hear each other over DDS: which of two
messages comes first, and whether a report comes before or after the frame a robot is
stepping on, depends on the machine's load. A decision that used every message already
received would change from run to run with those arrival times (a companion's report
heard just before one step or just after it, an order taken before or after a frame).

So a node that acts at a sim time (a member on a camera frame, at the frame's stamp; the
leader's decision, at the period's due time) uses exactly the inputs stamped at least
``delay_s`` before that time, in stamp order, whatever order they came in; later ones wait
for its next action. ``delay_s`` is room for delivery: an input counts as soon as it is
certain to have come, and a run repeats as long as every message takes less than
``delay_s`` of sim time to arrive (0.25 s sim is 125 ms of wall time at the demo's 2x real
time; the team's frame-to-move latency is about 14 ms at the median). An input that comes
after its time is still used, at the next action, and counted (:attr:`Inbox.late`): the
node's diagnostics show it, so a run that may not repeat says so.

Pure: no clock, no ROS. Used by the member node, the leader node and the headless runner.
"""

from __future__ import annotations

from collections.abc import Hashable
import heapq
import itertools
from typing import Generic, TypeVar

INPUT_DELAY_S = 0.25
"""Sim time from an input's stamp to the first action that uses it [s] (module docstring):
half of the sim's 0.5 s frame period, so the reports and orders of one frame are used at
the next frame, and every one has a quarter of a second to arrive."""
MAX_HELD = 10_000
"""The most inputs an inbox holds (a robot that has not stepped for a long while, its camera
dead): beyond it the oldest is dropped, and counted (:attr:`Inbox.dropped`)."""

Item = TypeVar('Item')


class Inbox(Generic[Item]):
    """
    Hold inputs until their time; hand them out in stamp order (module docstring).

    :param delay_s: sim time from an input's stamp to the first action that uses it [s].
    """

    def __init__(self, delay_s: float = INPUT_DELAY_S) -> None:
        """Start empty, with nothing taken yet."""
        if not delay_s >= 0.0:
            raise ValueError(f'delay_s must be >= 0, got {delay_s}')
        self.delay_s = delay_s
        self._held: list[tuple[float, Hashable, int, Item]] = []
        self._count = itertools.count()
        self._taken_to_s = float('-inf')
        """The latest action time inputs were taken for [s]."""
        self.late = 0
        """Inputs that came after the action that should have used them."""
        self.dropped = 0
        """Inputs dropped unused because the inbox was full (:data:`MAX_HELD`)."""

    def put(self, stamp_s: float, key: Hashable, item: Item) -> None:
        """
        Hold one input.

        :param stamp_s: the sim time the input describes (its header stamp) [s].
        :param key: orders inputs of the same stamp (e.g. ``(kind, robot, sequence)``), so
            the order does not depend on arrival; keys of one inbox must compare.
        :param item: the input.
        """
        if stamp_s + self.delay_s <= self._taken_to_s:
            self.late += 1
        heapq.heappush(self._held, (stamp_s, key, next(self._count), item))
        if len(self._held) > MAX_HELD:
            heapq.heappop(self._held)
            self.dropped += 1

    def take(self, now_s: float) -> list[Item]:
        """
        Return the inputs for an action at ``now_s``: stamped ``delay_s`` or more before it.

        :param now_s: sim time of the action (a frame's stamp, a decision's due time) [s].
        :return: those inputs, by stamp then key; they leave the inbox.
        """
        self._taken_to_s = max(self._taken_to_s, now_s)
        due = []
        while self._held and self._held[0][0] + self.delay_s <= now_s:
            due.append(heapq.heappop(self._held)[3])
        return due

    def __len__(self) -> int:
        """Return how many inputs wait."""
        return len(self._held)
