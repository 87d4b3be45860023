"""
Subscribe to a topic so that any publisher connects and a late joiner still gets the history.

A volatile subscription matches every publisher, a default one included, but receives no
history; a transient-local one receives what our latched publishers kept (the current
order, the block reports seen before a leader restarted) but matches no volatile publisher.
:func:`subscribe_with_history` makes both and hands each message to the callback once.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any

from hrl_search_ros.qos import HISTORY
from rclpy.callback_groups import CallbackGroup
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
    return (node.create_subscription(msg_type, topic, once, live,
                                     callback_group=callback_group),
            node.create_subscription(msg_type, topic, once, HISTORY,
                                     callback_group=callback_group))
