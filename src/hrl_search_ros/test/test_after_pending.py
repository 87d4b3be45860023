"""AfterPending: a delayed node's due timer judges after the messages waiting beside it."""

from __future__ import annotations

import os
import time

from hrl_search_ros.after_pending import AfterPending
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Int32

PERIOD_S = 0.2


def test_deferred_work_sees_the_message_that_waited_beside_its_timer() -> None:
    context = Context()
    # A domain of its own (tests choose 1..100 from the pid): nobody else's Int32 arrives.
    rclpy.init(context=context, domain_id=101 + os.getpid() % 100)
    try:
        node = rclpy.create_node('after_pending_test', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        received: list[int] = []
        seen_by_plain: list[int] = []
        seen_by_deferred: list[int] = []
        node.create_subscription(Int32, 'beat', lambda m: received.append(m.data), 10)
        node.create_timer(PERIOD_S, lambda: seen_by_plain.append(len(received)))
        node.create_timer(PERIOD_S, AfterPending(
            node, lambda: seen_by_deferred.append(len(received))))
        publisher = node.create_publisher(Int32, 'beat', 10)
        deadline = time.monotonic() + 10.0
        while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        seen_by_plain.clear()  # the timers may have run while discovery went on
        seen_by_deferred.clear()
        # The node is "stalled": a message arrives and both timers fall due before it spins.
        publisher.publish(Int32(data=1))
        time.sleep(2 * PERIOD_S)
        while not (seen_by_plain and seen_by_deferred) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        # rclpy runs the due timer first: a plain timer judges before the message is taken.
        assert seen_by_plain[0] == 0
        assert seen_by_deferred[0] == 1
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
