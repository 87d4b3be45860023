"""
Malformed and out-of-range messages are dropped and counted; the leader carries on.

The leader node runs in this process on its own context (style rule 2: nodes are
importable and composable), with a probe node publishing bad heartbeats and reports.
"""

from __future__ import annotations

import math
import time

from hrl_search_msgs.msg import BlockStatus, Heartbeat, RobotState, TeamState
from leader_node.leader import LeaderNode
from leader_node.qos import heartbeat_qos, REPORTS
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

DEADLINE_S = 30.0


def heartbeat(**fields: object) -> Heartbeat:
    """Return a healthy heartbeat of member_1, with ``fields`` changed."""
    message = Heartbeat(robot_name='member_1', health=Heartbeat.HEALTH_OK, energy=0.9,
                        partition=1, block=1)
    for name, value in fields.items():
        setattr(message, name, value)
    return message


def test_bad_messages_are_dropped_and_counted_and_good_ones_still_count(
        ros_domain: int) -> None:
    context = Context()
    rclpy.init(context=context)
    try:
        leader = LeaderNode(context=context)
        probe = rclpy.create_node('probe', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(leader)
        executor.add_node(probe)
        beats = probe.create_publisher(Heartbeat, '/member_1/heartbeat', heartbeat_qos(0.5))
        reports = probe.create_publisher(BlockStatus, '/member_1/block_status', REPORTS)
        states: list[TeamState] = []
        probe.create_subscription(TeamState, '/leader/team_state', states.append, 1)
        deadline = time.monotonic() + DEADLINE_S
        while beats.get_subscription_count() == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)

        beats.publish(heartbeat(robot_name='member_2'))  # on member_1's topic
        beats.publish(heartbeat(health=9))
        beats.publish(heartbeat(energy=1.5))
        beats.publish(heartbeat(partition=3, block=1))
        reports.publish(BlockStatus(robot_name='member_1', partition=1, block=8, status=1,
                                    confidence=0.9))
        reports.publish(BlockStatus(robot_name='member_1', partition=1, block=2, status=7,
                                    confidence=0.9))
        while leader.dropped_messages < 6 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        assert leader.dropped_messages == 6
        assert leader.team.robots['member_1'].last_heard_s is None

        beats.publish(heartbeat(energy=math.nan))
        while (not states or states[-1].robots[0].state != RobotState.STATE_WORKING) and (
                time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.1)
        assert states[-1].robots[0].robot_name == 'member_1'
        assert states[-1].robots[0].state == RobotState.STATE_WORKING
        assert leader.dropped_messages == 6
    finally:
        rclpy.try_shutdown(context=context)
