"""
QoS profiles of every hrl_search topic, defined once, each with the reason for it.

The rule: a subscription asks for no more than rclpy's default publisher offers (reliable,
volatile, no deadline: ``create_publisher(T, name, 10)``), so a heartbeat, battery reading,
order or camera frame from any standard publisher (a bridge, a C++ driver, a test) connects.
Our own publishers offer more (transient local, deadlines); DDS matches a subscription to
every publisher that offers at least what the subscription requests.
"""

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy, HistoryPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy)


def _profile(depth: int, reliable: bool = True, latched: bool = False,
             deadline_s: float | None = None) -> QoSProfile:
    profile = QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
    if deadline_s is not None:
        profile.deadline = Duration(seconds=deadline_s)
    return profile


# --- Publishers --------------------------------------------------------------------------

LATCHED = _profile(1, latched=True)
"""Orders, the team state, batteries, ground truth, a member's navigation goal: only the latest
value matters, and a node that starts or restarts late must still get it (Nav2's
amcl_pose_qos)."""

REPORTS = _profile(100, latched=True)
"""Block reports: events the leader must not miss; the last 100 are kept for a leader or tool
that joins late (a robot may see a survivor seconds after start, before discovery ends)."""

COMMANDS = _profile(20)
"""Moves (published and subscribed): commands the sim must not miss, meaningless later."""

CLOCK = _profile(1)
"""``/clock``: only the latest matters. rclpy's time source subscribes best effort, depth 1
(Jazzy's ``TimeSource``), so every clock publisher matches; a reliable one also matches a
default subscriber (an echo)."""

CAMERA = qos_profile_sensor_data
"""Camera frames (published and subscribed): best effort, latest only; a stale frame is
useless, and a best-effort subscription also matches a reliable camera driver."""


def heartbeat_publisher(period_s: float) -> QoSProfile:
    """
    Return the heartbeat publisher's QoS: reliable, volatile, offering a deadline of a period.

    The offered deadline tells a subscriber that asks for one how often to expect a beat; the
    leader asks for none (DDS deadlines count wall time, and the failure decision follows
    sim time, see hrl_search_core.team).

    :param period_s: the heartbeat period [s].
    """
    return _profile(5, deadline_s=period_s)


# --- Subscriptions: never more than a default publisher offers ---------------------------

LATEST = _profile(1)
"""The latest value of a state topic (assignment, team state, battery), reliable: an order
must not be lost on the way. The sim also publishes its robots' poses so: reliable, so a
default subscriber (an echo, RViz) matches."""

POSES = _profile(1, reliable=False)
"""A robot's pose, latest only, best effort: every localisation publisher matches (amcl's
reliable, odometry's best effort), and the next pose replaces a lost one (the sim sends one
per pose period and one at each arrival)."""

HEARTBEATS = _profile(100, reliable=False)
"""Heartbeats: best effort, no deadline requested (a default publisher offers none; a
best-effort subscription matches a reliable publisher too). A beat is news only while it is
fresh: a reliable reader delivers in order, so one lost beat would hold every later one back
until the writer repairs it (Fast DDS: up to its 3 s heartbeat period), a silence longer than
the 2 s timeout made by the transport (the likely cause of a false standby seen as a link came
back in the netns team). Best effort hands on the next beat, 0.5 s later. Deep enough for a
flood (issue 12): the leader reads the queue dry at every wake
(``subscriptions.subscribe_draining``), so the depth must hold what a flood of 1,000 messages
a second on the topic brings while the leader does something else for 0.1 s (a decision, a
team-state publish on a loaded core); a real beat further back is evicted before it is read."""

EVENTS = _profile(100)
"""Block reports as they happen; reliable and deep enough for a burst."""

HISTORY = _profile(100, latched=True)
"""The history our own latched publishers keep, for a node that starts late; used only beside
a volatile subscription (see hrl_search_ros.subscriptions), never alone. The leader's block
reports use it (a restarted leader must relearn which blocks were seen, and where the
survivors are) and a member's ``destroyed`` (a member restarted after its robot was destroyed
still learns it). A volatile publisher's messages arrive through the first subscription; its
own process warns of "incompatible QoS" for this second one (rclpy's publisher-side default),
and the subscribing node logs once that it keeps no history."""
