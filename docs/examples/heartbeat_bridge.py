"""
A heartbeat from a publisher of your own: what a bridge or a robot's own computer sends.

    python3 docs/examples/heartbeat_bridge.py /fleet/robot_a/heartbeat robot_a [KEY_FILE]

Publishes ``hrl_search_msgs/Heartbeat`` with rclpy's default QoS (reliable, volatile, no
deadline: ``create_publisher(T, topic, 10)``) every 0.5 s for 10 s, stamped with the wall
clock (run the leader without sim time, or use a node that follows /clock). With a key file
(the team's, mode 600) each beat is signed, as a leader with ``team_key_file`` requires.
"""

from __future__ import annotations

from pathlib import Path
import sys

from hrl_search_msgs.msg import Heartbeat
from hrl_search_ros.auth import read_key_file, TeamAuth
import rclpy
from std_msgs.msg import Header


def main(argv: list[str]) -> int:
    """Publish the heartbeats; return the exit code."""
    topic, robot = argv[0], argv[1]
    auth = TeamAuth(read_key_file(Path(argv[2]))) if len(argv) > 2 else None
    rclpy.init()
    node = rclpy.create_node('heartbeat_bridge')
    publisher = node.create_publisher(Heartbeat, topic, 10)
    sequence = 0

    def beat() -> None:
        nonlocal sequence
        message = Heartbeat(header=Header(stamp=node.get_clock().now().to_msg()),
                            robot_name=robot, sequence=sequence, health=Heartbeat.HEALTH_OK,
                            energy=0.9, partition=1, block=1, mode=Heartbeat.MODE_ACTIVE)
        publisher.publish(message if auth is None else auth.sign(message))
        sequence += 1

    node.create_timer(0.5, beat)
    end = node.get_clock().now().nanoseconds + 10 * 10**9
    while rclpy.ok() and node.get_clock().now().nanoseconds < end:
        rclpy.spin_once(node, timeout_sec=0.1)
    node.get_logger().info(f'sent {sequence} heartbeats on {topic}')
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
