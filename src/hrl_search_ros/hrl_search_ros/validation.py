"""
Checking received messages: the error that names the bad field, and counting what is dropped.

Each node's ``conversions.py`` checks a message with pure functions that raise
:class:`MalformedMessage`; the node hands the error to its :class:`DropCounter`, which counts
it by topic and field and logs a throttled warning, and the node carries on.
"""

from __future__ import annotations

from collections import Counter
import time

from builtin_interfaces.msg import Time
from hrl_search_ros.stamps import time_to_seconds
from rclpy.impl.rcutils_logger import RcutilsLogger

FUTURE_TOLERANCE_S = 5.0
"""A stamp this far ahead of the receiver's clock is refused [s]. The nodes of one sim agree to
a few ticks when idle, but a busy receiver reads its clock late (at 2x real time, 1 s of
backlog is 2 s of sim time), and a good message refused as "future" would look like
silence: refuse only what no lag explains, another clock or a forged stamp."""
WARN_THROTTLE_S = 5.0


class MalformedMessage(ValueError):
    """A received message with a field out of range; the node drops it and counts it."""

    def __init__(self, field: str, problem: str) -> None:
        """Name the bad ``field`` and what is wrong with it."""
        super().__init__(f'{field}: {problem}')
        self.field = field


def check_stamp(stamp: Time, now_s: float, max_age_s: float) -> float:
    """
    Return a message stamp in seconds if it is neither stale nor from the future.

    :param stamp: the message's header stamp.
    :param now_s: the receiver's clock [s].
    :param max_age_s: the oldest a message may be [s]; ``math.inf`` accepts any age.
    :raises MalformedMessage: naming ``header.stamp``.
    """
    stamp_s = time_to_seconds(stamp)
    if stamp_s > now_s + FUTURE_TOLERANCE_S:
        raise MalformedMessage('header.stamp', f'{stamp_s:.2f} s is in the future '
                               f'(clock {now_s:.2f} s)')
    if stamp_s < now_s - max_age_s:
        raise MalformedMessage('header.stamp', f'{stamp_s:.2f} s is stale '
                               f'(clock {now_s:.2f} s, max age {max_age_s} s)')
    return stamp_s


class DropCounter:
    """
    Count dropped messages by topic and field; warn at most every few seconds.

    The throttle is its own (wall time, as rclpy's): a throttled call of an rclpy logger
    still finds its caller's source line (``inspect.getframeinfo``), about 0.5 ms, 20 times
    the HMAC check; under a flood of bad messages that cost alone made the leader read its
    heartbeat queue slower than the flood filled it (issue 12).
    """

    def __init__(self, logger: RcutilsLogger) -> None:
        """Log through ``logger``."""
        self._logger = logger
        self.counts: Counter[str] = Counter()
        """Drops by ``'<topic>.<field>'``, e.g. ``'heartbeat.energy'``."""
        self._warned_s = -WARN_THROTTLE_S

    @property
    def total(self) -> int:
        """Return how many messages were dropped."""
        return sum(self.counts.values())

    def drop(self, topic: str, error: MalformedMessage, source: str = '') -> None:
        """Count a dropped message and warn (throttled), naming the topic and field."""
        self.counts[f'{topic}.{error.field}'] += 1
        now_s = time.monotonic()
        if now_s - self._warned_s < WARN_THROTTLE_S:
            return
        self._warned_s = now_s
        self._logger.warning(
            f'dropped a malformed {topic}{f" from {source}" if source else ""}: {error} '
            f'({self.total} dropped so far)')

    def summary(self) -> str:
        """Return one line: the total and the count per topic and field."""
        return f'dropped {self.total} malformed messages: {dict(sorted(self.counts.items()))}'
