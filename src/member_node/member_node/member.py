"""Member robot node: ROS glue around hrl_search_core (heartbeats and orders)."""

from __future__ import annotations

import math

from hrl_search_core.building import load_building
from hrl_search_msgs.msg import Assignment, Heartbeat
from member_node.qos import ASSIGNMENT, heartbeat_qos
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_msgs.msg import Header


class MemberNode(Node):
    """One member robot: heartbeats to the leader, obeys its orders."""

    def __init__(self) -> None:
        super().__init__('member')
        building_file = self.declare_parameter(
            'building_file', '', ParameterDescriptor(
                description='Building YAML shared by sim, leader and members; '
                            'empty = the embedded paper building', read_only=True)).value
        period = self.declare_parameter(
            'heartbeat_period', 0.5, ParameterDescriptor(
                description='Heartbeat period [s, sim time]',
                floating_point_range=[FloatingPointRange(from_value=0.01, to_value=60.0)])
        ).value
        self._name = self.get_namespace().strip('/')
        building = load_building(building_file)
        self._robot = building.robot(self._name)
        self._position = self._robot.start
        self._assigned = self._robot.start[0]
        self._standby = False
        self._sequence = 0
        self._heartbeat_pub = self.create_publisher(Heartbeat, 'heartbeat', heartbeat_qos(period))
        self.create_subscription(Assignment, 'assignment', self._on_assignment, ASSIGNMENT)
        self._heartbeat_timer = self.create_timer(period, self._on_heartbeat_timer)
        self.get_logger().info(f'{self._name} ready in block {self._position}, '
                               f'heartbeat every {period} s')

    def _on_assignment(self, message: Assignment) -> None:
        self._standby = message.mode == Assignment.MODE_STANDBY
        if message.partition:
            self._assigned = message.partition
        self.get_logger().info(f'order: {"standby" if self._standby else "active"} '
                               f'partition {message.partition} ({message.detail})')

    def _on_heartbeat_timer(self) -> None:
        self._heartbeat_pub.publish(Heartbeat(
            header=Header(stamp=self.get_clock().now().to_msg()), robot_name=self._name,
            sequence=self._sequence, health=Heartbeat.HEALTH_OK, energy=math.nan,
            partition=self._position[0], block=self._position[1],
            assigned_partition=self._assigned,
            mode=Heartbeat.MODE_STANDBY if self._standby else Heartbeat.MODE_ACTIVE))
        self._sequence += 1


def main(args: list[str] | None = None) -> None:
    """Run one member node (start it in the robot's namespace) until Ctrl-C or shutdown."""
    rclpy.init(args=args)
    node = MemberNode()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
