"""
Subscribe to a topic so that any publisher connects and a late joiner still gets the history.

A volatile subscription matches every publisher, a default one included, but receives no
history; a transient-local one receives what our latched publishers kept (the current
order, the block reports seen before a leader restarted) but matches no volatile publisher.
:func:`subscribe_with_history` makes both and hands each message to the callback once.

A publisher the transient-local one cannot match is never lost through it alone: whatever
matches it (reliable, transient local) matches the volatile one too. So rclpy's default
warning for it, "offering incompatible QoS. No messages will be received from it", is
wrong for a volatile publisher, whose messages do arrive; the history subscription says what
is true instead, once per topic, and leaves a publisher the live subscription cannot hear
either (best effort) to the live one's own warning.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any

from hrl_search_ros.qos import HISTORY
from rclpy.callback_groups import CallbackGroup
from rclpy.event_handler import QoSRequestedIncompatibleQoSInfo, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

RECENT = 64
"""Messages remembered to drop the second copy; both copies arrive within milliseconds."""


class _Once:
    """Call ``callback`` once per distinct message of the last :data:`RECENT`."""

    def __init__(self, callback: Callable[[Any], None]) -> None:
        self._callback = callback
        self._recent: deque[Any] = deque(maxlen=RECENT)

    def __call__(self, message: Any) -> None:
        if any(message == seen for seen in self._recent):
            return
        self._recent.append(message)
        self._callback(message)


def subscribe_with_history(node: Node, msg_type: Any, topic: str,
                           callback: Callable[[Any], None], live: QoSProfile,
                           callback_group: CallbackGroup | None = None
                           ) -> tuple[Subscription, Subscription]:
    """
    Subscribe volatile (``live``) and transient local; deliver each message once.

    :param node: the node that subscribes.
    :param msg_type: the message type.
    :param topic: the topic name (relative names resolve in the node's namespace).
    :param callback: called once per distinct message.
    :param live: the volatile profile, one a default publisher matches.
    :param callback_group: the group of both subscriptions (one group, so the callback
        never runs twice at once).
    :return: (the live subscription, the history subscription).
    """
    once = _Once(callback)
    said: list[bool] = []

    def no_history(event: QoSRequestedIncompatibleQoSInfo) -> None:
        # The event names one policy, not the publisher: say what holds for any of them.
        if not said:
            said.append(True)
            node.get_logger().info(
                f"a publisher on '{topic}' keeps no history for this node (not reliable and "
                'transient local): its messages from before this node started are not '
                'received; later ones arrive through the live subscription if it is reliable')

    return (node.create_subscription(msg_type, topic, once, live,
                                     callback_group=callback_group),
            node.create_subscription(
                msg_type, topic, once, HISTORY, callback_group=callback_group,
                event_callbacks=SubscriptionEventCallbacks(incompatible_qos=no_history)))


def subscribe_draining(node: Node, msg_type: Any, topic: str,
                       callback: Callable[[Any], None], qos: QoSProfile,
                       callback_group: CallbackGroup | None = None) -> Subscription:
    """
    Subscribe so that one executor wake hands on every message already queued.

    rclpy's executor takes one message per wake and rebuilds its wait set in between, about
    a millisecond of Python in a node with many entities: under a flood of the topic its
    queue (KEEP_LAST) turns over faster than it is read, and a real message is evicted
    before it is taken (issue 12: forged heartbeats put a live robot on standby). Taking
    the rest of the queue in the same callback costs one take (C, with deserialization) per
    message. At most ``qos.depth`` more are taken per wake, so other callbacks still run.

    :param qos: the subscription's profile; its depth bounds one drain.
    """
    subscription: list[Subscription] = []

    def drain(message: Any) -> None:
        callback(message)
        for _ in range(qos.depth):
            with subscription[0].handle:
                taken = subscription[0].handle.take_message(msg_type, False)
            if taken is None:
                return
            callback(taken[0])

    subscription.append(node.create_subscription(msg_type, topic, drain, qos,
                                                 callback_group=callback_group))
    return subscription[0]
