"""
Run a timer's work after the messages already waiting beside it.

rclpy's executor handles the entities of one wait in a fixed order: due timers, then
subscriptions (one message each), then guard conditions. A node that was not scheduled for
a while (a loaded machine, a long callback) wakes with its clock moved on, its timers due and
messages queued; a timer that judges what has arrived ("no heartbeat for 2 s") would judge
before the messages that prove the contrary are taken. :class:`AfterPending` turns the timer
into a trigger: the work runs from a guard condition, so at the earliest in the next wait,
after every subscription that has a message has been served once more. A heartbeat that
came in time is counted in time, whatever the node's own delay.
"""

from __future__ import annotations

from collections.abc import Callable

from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node


class AfterPending:
    """A callable that schedules ``work`` behind the node's pending messages."""

    def __init__(self, node: Node, work: Callable[[], None],
                 callback_group: CallbackGroup | None = None) -> None:
        """
        Create the guard condition on ``node``.

        :param work: what to run; it runs once however often it was scheduled meanwhile.
        :param callback_group: the group ``work`` runs in (the node's default when None);
            the subscriptions it must follow should be in the same group or run meanwhile.
        """
        self._guard = node.create_guard_condition(work, callback_group=callback_group)

    def __call__(self) -> None:
        """Schedule the work (use as a timer's callback)."""
        self._guard.trigger()
