"""
Publish ``std_msgs/String`` messages ``n=0``, ``n=1``, ... on a topic at a fixed rate.

Run as its own process by the tool tests: ``publish_rate.py TOPIC RATE_HZ [COUNT]``. It starts
when a subscriber has matched (the topic is volatile: nothing is lost to discovery); with a
COUNT it stops publishing after COUNT messages (and keeps running until killed).
"""

import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_msgs.msg import String


class RatePublisher(Node):
    """Publish a numbered string every period, up to a count."""

    def __init__(self, topic: str, rate_hz: float, count: int | None) -> None:
        super().__init__('rate_publisher')
        self._publisher = self.create_publisher(String, topic, 10)
        self._count = count
        self._sent = 0
        self.create_timer(1.0 / rate_hz, self._tick)

    def _tick(self) -> None:
        if self._count is not None and self._sent >= self._count:
            return
        if not self._sent and not self._publisher.get_subscription_count():
            return
        self._publisher.publish(String(data=f'n={self._sent}'))
        self._sent += 1


def main() -> None:
    """Publish until killed."""
    args = rclpy.utilities.remove_ros_args(sys.argv)[1:]
    rclpy.init(args=sys.argv)
    node = RatePublisher(args[0], float(args[1]), int(args[2]) if len(args) > 2 else None)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
