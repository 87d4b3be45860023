"""
Flood a robot's heartbeat topic with forged or malformed heartbeats.

Run as its own process by the flood test: ``flood.py TOPIC ROBOT KIND RATE``; KIND
``forged`` (well-formed, with a random mac) or ``malformed`` (bad fields); RATE messages a
second (0: as fast as it can), sent in bursts every ``BURST_S``. It starts when a
subscriber has matched and prints the number sent, once a second.
"""

import os
import sys
import time

from builtin_interfaces.msg import Time
from hrl_search_msgs.msg import Heartbeat
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import Header

BURST_S = 0.01
"""Wall time slept when the flood is ahead of its rate [s]."""


def main() -> None:
    """Publish until killed."""
    topic, robot, kind, rate = *sys.argv[1:4], float(sys.argv[4])
    rclpy.init()
    node = rclpy.create_node('flood')
    publisher = node.create_publisher(Heartbeat, topic, 10)
    sent, last = 0, time.monotonic()
    began = last
    mac = list(os.urandom(32))
    try:
        while not publisher.get_subscription_count():
            rclpy.spin_once(node, timeout_sec=0.1)
        while rclpy.ok():
            if kind == 'forged':
                message = Heartbeat(header=Header(stamp=Time(sec=10**6)), robot_name=robot,
                                    sequence=10**9 + sent, health=Heartbeat.HEALTH_FAULT,
                                    fault=Heartbeat.FAULT_OTHER, energy=0.5, mac=mac)
            else:
                message = Heartbeat(robot_name=robot, health=200, energy=-1.0)
            publisher.publish(message)
            sent += 1
            if rate > 0 and sent >= rate * (time.monotonic() - began):
                time.sleep(BURST_S)
            if time.monotonic() - last >= 1.0:
                last = time.monotonic()
                print(f'sent {sent}', flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
