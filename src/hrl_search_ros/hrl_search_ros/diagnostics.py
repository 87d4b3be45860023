"""
``/diagnostics``: one ``diagnostic_msgs/DiagnosticStatus`` per node, once a second.

The key/value lists are built by pure functions (tested without ROS); :class:`Diagnostics`
publishes them from a timer on the steady wall clock, so a node whose sim clock has stopped
(no ``/clock``) still reports, which is when one most wants to look.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Mapping
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from hrl_search_ros.after_pending import AfterPending
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

TOPIC = '/diagnostics'
"""Absolute, as the ROS convention (and diagnostic_aggregator) expects."""
PERIOD_S = 1.0
"""Publication period [s, wall time]."""
QOS_DEPTH = 10
"""Default QoS (reliable, volatile), as diagnostic_updater publishes."""

OK: bytes = DiagnosticStatus.OK
WARN: bytes = DiagnosticStatus.WARN
ERROR: bytes = DiagnosticStatus.ERROR

Values = list[tuple[str, str]]
"""(key, value) pairs of one status, in display order."""


class RateMeter:
    """Count events and give their rate over the last ``window_s`` seconds."""

    def __init__(self, window_s: float = 5.0) -> None:
        """Measure over ``window_s`` [s] of the clock the caller passes."""
        self._window_s = window_s
        self._times: deque[float] = deque()
        self.total = 0
        """Events counted since the start."""

    def tick(self, now_s: float) -> None:
        """Count one event at ``now_s`` [s]."""
        self._times.append(now_s)
        self.total += 1

    def rate(self, now_s: float) -> float:
        """Return events per second over the window ending at ``now_s``."""
        while self._times and self._times[0] < now_s - self._window_s:
            self._times.popleft()
        return len(self._times) / self._window_s


def drop_values(counts: Mapping[str, int]) -> Values:
    """Return the dropped-message total and the count per ``<topic>.<field>``."""
    values = [('dropped messages', str(sum(counts.values())))]
    values += [(f'dropped {key}', str(count)) for key, count in sorted(counts.items())]
    return values


def heartbeat_values(now_s: float | None, last_heard: Mapping[str, float | None],
                     timeout_s: float) -> tuple[bytes, str, Values]:
    """
    Return (level, message, values) of the heartbeat age of each robot.

    :param now_s: the leader's clock [s]; None while it is not valid.
    :param last_heard: robot -> sim time of its last accepted heartbeat (None = never).
    :param timeout_s: the heartbeat timeout: an older beat is a WARN.
    """
    values: Values = []
    late = []
    for robot, heard in last_heard.items():
        if heard is None or now_s is None:
            values.append((f'heartbeat age {robot}', 'never heard'))
            late.append(robot)
            continue
        age = now_s - heard
        values.append((f'heartbeat age {robot}', f'{age:.2f} s'))
        if age > timeout_s:
            late.append(robot)
    if not late:
        return OK, f'{len(last_heard)} robots heard', values
    return WARN, f'not heard within {timeout_s} s: {", ".join(late)}', values


def qtable_values(path: str, saved_at_s: float | None, rows: int, size_bytes: int,
                  error: str | None) -> tuple[bytes, str, Values]:
    """
    Return (level, message, values) of a member's Q-table save state.

    :param path: the Q-table file.
    :param saved_at_s: wall time of the last save that reached the disk; None = none yet.
    :param rows: rows in the last save.
    :param size_bytes: size of the file after it.
    :param error: the last save's error, None if it succeeded (or none was tried).
    """
    values = [('qtable file', path),
              ('qtable last save', 'never' if saved_at_s is None else f'{saved_at_s:.3f}'),
              ('qtable rows', str(rows)), ('qtable bytes', str(size_bytes)),
              ('qtable save', 'error' if error else 'ok')]
    if error:
        return ERROR, f'Q-table save failed: {error}', values + [('qtable error', error)]
    return OK, 'Q-table saved' if saved_at_s is not None else 'no Q-table save yet', values


def rate_value(key: str, rate: float) -> Values:
    """Return one rate as ``'<key>': '<rate> /s'``."""
    return [(key, f'{rate:.2f}' if math.isfinite(rate) else 'nan')]


def status(name: str, hardware_id: str, level: bytes, message: str,
           values: Values) -> DiagnosticStatus:
    """Return a DiagnosticStatus of (key, value) pairs."""
    return DiagnosticStatus(level=level, name=name, message=message,
                            hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=v) for k, v in values])


class Diagnostics:
    """Publish ``status_of()`` on ``/diagnostics`` every :data:`PERIOD_S` of wall time."""

    def __init__(self, node: Node, status_of: Callable[[], DiagnosticStatus]) -> None:
        """Create the publisher and the timer on ``node``."""
        self._node = node
        self._status_of = status_of
        self._publisher = node.create_publisher(DiagnosticArray, TOPIC, QOS_DEPTH)
        # After the messages waiting beside the timer: a node that was delayed reports the
        # heartbeats and frames it has received, not its own backlog.
        self._timer = node.create_timer(PERIOD_S, AfterPending(node, self._publish),
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _publish(self) -> None:
        array = DiagnosticArray(status=[self._status_of()])
        array.header.stamp = self._node.get_clock().now().to_msg()
        self._publisher.publish(array)
