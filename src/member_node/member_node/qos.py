"""QoS profiles of the member node, each a named decision."""

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy, HistoryPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy)

# Camera frames: best effort, latest only; a stale frame is useless.
CAMERA = qos_profile_sensor_data

# The leader's orders and team state, and the sim's battery reports: reliable and transient
# local, so a member that starts or restarts late still gets the current value (they must
# match the publishers' profiles).
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)

# Block reports: events the leader must not miss, kept for a leader or tool that joins
# late (a robot may see a survivor once, seconds after start, before discovery completes).
REPORTS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)

# Moves are commands the sim must not miss.
EVENTS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20,
                    reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)


def heartbeat_qos(period_s: float) -> QoSProfile:
    """
    Return the heartbeat publisher QoS, offering a deadline of one heartbeat period.

    DDS matches a publisher only if its offered deadline is no longer than the subscriber's
    requested one (the leader requests its heartbeat timeout), so offer the shortest.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE,
                      deadline=Duration(seconds=period_s))
