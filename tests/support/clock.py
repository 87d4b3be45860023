"""
Publish /clock, ``RATE`` times faster than wall time, from 1 s: a sim clock without the sim.

Run as its own process (``python3 clock.py [RATE]``) by the system tests that need sim time
but no frames: the leader times heartbeats on it.
"""

import sys

from builtin_interfaces.msg import Time
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

TICK_S = 0.02
"""Wall time between two ticks [s]."""


class ClockPublisher(Node):
    """Tick /clock from 1 s on, ``rate`` x ``TICK_S`` of sim time per tick."""

    def __init__(self, rate: float) -> None:
        super().__init__('clock')
        self._step_ns = int(rate * TICK_S * 1e9)
        self._now_ns = 1_000_000_000
        self._publisher = self.create_publisher(Clock, '/clock', 10)
        self.create_timer(TICK_S, self._tick)

    def _tick(self) -> None:
        self._now_ns += self._step_ns
        self._publisher.publish(Clock(clock=Time(sec=self._now_ns // 1_000_000_000,
                                                 nanosec=self._now_ns % 1_000_000_000)))


def main() -> None:
    """Spin until interrupted."""
    rclpy.init()
    node = ClockPublisher(float(sys.argv[1]) if len(sys.argv) > 1 else 1.0)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
