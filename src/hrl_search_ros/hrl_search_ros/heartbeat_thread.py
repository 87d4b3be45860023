"""
A heartbeat that nothing else in its process can hold back: its own node, executor and thread.

A member's heartbeat is its liveness: the leader puts a robot that falls silent for the
timeout on standby (``hrl_search_core.team``). On sim time a timer fires only once the
node has taken the sim's ``/clock``, so a beat shares the fate of whatever its executor
does before it: a callback group of its own on a ``MultiThreadedExecutor`` did not keep it
free (the clock is taken by the node's executor, whose one dispatching thread rebuilds the
whole node's wait set on every wake and was seen busy there while stamps skipped 1-1.6 s).
:class:`HeartbeatThread` gives the beat a small node (``<node>_heartbeat`` in the same
namespace) with a clock, a timer and a publisher only, spun by a ``SingleThreadedExecutor``
in a thread of its own; the owner's executor can be as busy as it likes. A frozen or killed
process still stops every beat (they are threads of one process), which is the point.
"""

from __future__ import annotations

from collections.abc import Callable
import threading
from typing import Any

from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.time import Time

HEARTBEAT_NODE_SUFFIX = '_heartbeat'
"""The heartbeat's node is the owner's name with this after it."""
WAKE_S = 0.2
"""The thread's longest wait, so :meth:`HeartbeatThread.close` never waits long."""


class HeartbeatThread:
    """Publish ``beat(now)`` every ``period_s`` of the owner's clock, from a thread of its own."""

    def __init__(self, owner: Node, msg_type: Any, topic: str, period_s: float,
                 qos: QoSProfile, beat: Callable[[Time], Any]) -> None:
        """
        Make the heartbeat's node beside ``owner`` and start its thread.

        :param owner: the node whose heartbeat this is: its context, namespace, ``/clock``
            remapping and ``use_sim_time`` are the heartbeat node's.
        :param msg_type: the heartbeat's message type.
        :param topic: the heartbeat topic, resolved against the owner (its remappings hold).
        :param period_s: [s, of the owner's clock: sim time on sim time].
        :param qos: the publisher's QoS.
        :param beat: called on the heartbeat's thread with the time now; returns the message
            to publish, or None for none (a destroyed robot is silent). It may only read
            the owner's state.
        """
        clock_topic = owner.resolve_topic_name('/clock')
        # Not the process's arguments: they name the owner (``-r __node:=member``).
        self.node = Node(
            owner.get_name() + HEARTBEAT_NODE_SUFFIX, namespace=owner.get_namespace(),
            context=owner.context, use_global_arguments=False, start_parameter_services=False,
            cli_args=['--ros-args', '-r', f'/clock:={clock_topic}'],
            parameter_overrides=[Parameter(
                'use_sim_time', value=owner.get_parameter('use_sim_time').value)])
        self._beat = beat
        self._publisher = self.node.create_publisher(
            msg_type, owner.resolve_topic_name(topic), qos)
        self.node.create_timer(period_s, self._on_timer)
        self._executor = SingleThreadedExecutor(context=owner.context)
        self._executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(
            target=self._spin, name=f'{owner.get_name()} heartbeat', daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            while not self._stop.is_set() and self.node.context.ok():
                self._executor.spin_once(timeout_sec=WAKE_S)
        except ExternalShutdownException:
            pass

    def _on_timer(self) -> None:
        message = self._beat(self.node.get_clock().now())
        if message is not None:
            self._publisher.publish(message)

    def close(self) -> None:
        """Stop beating, join the thread and destroy the heartbeat's node."""
        self._stop.set()
        self._executor.wake()
        self._thread.join()
        self._executor.shutdown()
        self.node.destroy_node()
