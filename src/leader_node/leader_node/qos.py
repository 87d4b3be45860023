"""QoS profiles of the leader node, each a named decision."""

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Orders and the team summary must reach a member or tool that starts (or restarts) late:
# reliable, transient local, only the latest matters (Nav2's amcl_pose_qos).
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)

# Block reports: the members keep their last 100 for late joiners (transient local); ask
# for them, so a leader that starts or restarts late still learns what was seen.
REPORTS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def heartbeat_qos(timeout_s: float) -> QoSProfile:
    """
    Return the heartbeat subscription QoS: a DDS deadline of the heartbeat timeout.

    The deadline event is only an early warning (DDS counts wall-clock time, not /clock);
    the failure decision is hrl_search_core.team.Team.check_timeouts over sim-time stamps.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE,
                      deadline=Duration(seconds=timeout_s))
