"""Convert between seconds (sim or wall time, as floats) and ``builtin_interfaces/Time``."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time


def seconds_to_time(seconds: float | None) -> Time:
    """
    Return the ROS time of ``seconds``; None (never) and negative times give time zero.

    :param seconds: time [s], e.g. sim time since the start of the mission.
    """
    if seconds is None or not seconds > 0.0:
        return Time()
    whole = math.floor(seconds)
    return Time(sec=int(whole), nanosec=min(int(round((seconds - whole) * 1e9)), 999_999_999))


def time_to_seconds(stamp: Time) -> float:
    """Return a ROS time in seconds."""
    return stamp.sec + stamp.nanosec * 1e-9
