"""HeartbeatThread: the beat goes on while its owner's executor is held."""

from __future__ import annotations

import os
import threading
import time

from hrl_search_msgs.msg import Heartbeat
from hrl_search_ros.heartbeat_thread import HeartbeatThread
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from rclpy.time import Time

PERIOD_S = 0.1
HELD_S = 1.5


def test_beats_go_on_while_the_owner_executor_is_held_and_stop_when_it_says() -> None:
    context = Context()
    # A domain of its own (tests choose 1..100 from the pid): nobody else's beats arrive.
    rclpy.init(context=context, domain_id=101 + os.getpid() % 100)
    try:
        owner = rclpy.create_node('owner', namespace='/robot', context=context)
        listener = rclpy.create_node('listener', context=context)
        arrivals: dict[str, list[float]] = {'thread': [], 'timer': []}
        listener.create_subscription(Heartbeat, '/robot/heartbeat', lambda m: arrivals[
            m.robot_name].append(time.monotonic()), 100)
        silent = threading.Event()

        def beat(now: Time) -> Heartbeat | None:
            return None if silent.is_set() else Heartbeat(robot_name='thread')

        heartbeat = HeartbeatThread(owner, Heartbeat, 'heartbeat', PERIOD_S,
                                    QoSProfile(depth=10), beat)
        # The same beat from a plain timer of the owner, for contrast.
        plain = owner.create_publisher(Heartbeat, 'heartbeat', 10)
        owner.create_timer(PERIOD_S, lambda: plain.publish(Heartbeat(robot_name='timer')))
        listening = SingleThreadedExecutor(context=context)
        listening.add_node(listener)
        spinning = threading.Thread(target=listening.spin, daemon=True)
        spinning.start()
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(owner)
        deadline = time.monotonic() + 10.0
        while not (arrivals['thread'] and arrivals['timer']) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        # The owner's executor is held (a long callback, a stalled process's work).
        held = time.monotonic()
        time.sleep(HELD_S)
        during = {kind: [t for t in times if held < t < held + HELD_S]
                  for kind, times in arrivals.items()}
        assert not during['timer']
        assert len(during['thread']) >= HELD_S / PERIOD_S / 2, during
        gaps = [b - a for a, b in zip(during['thread'], during['thread'][1:])]
        assert max(gaps) < 5 * PERIOD_S, gaps
        # Silent when beat() says so (a destroyed robot), and gone after close().
        silent.set()
        time.sleep(2 * PERIOD_S)
        count = len(arrivals['thread'])
        time.sleep(3 * PERIOD_S)
        assert len(arrivals['thread']) == count
        heartbeat.close()
        listening.shutdown()
        owner.destroy_node()
        listener.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
