"""
Publishers with other QoS than the default: what reaches the nodes, and what they say.

A real leader and a real member run as processes of their own; this test publishes to their
inputs from its own rclpy process with best effort, depth 1, transient local and best effort
plus transient local. Every subscription is volatile, so durability and depth never stop a
message; the reliable ones (orders, team state, battery, block reports) cannot match a
best-effort publisher (DDS: a reliable reader needs a reliable writer), and then the node
says so in one warning naming the topic and the policy. The heartbeat and the camera and pose
are subscribed best effort and take every publisher. A default (volatile) publisher on a topic
the node also reads with history (block reports, ``destroyed``) is heard and is not told
"No messages will be received from it" (only that it keeps no history for a late joiner).
"""

from __future__ import annotations

from pathlib import Path
import re
import subprocess
import time

from harness import executable, Processes
from hrl_search_msgs.msg import BlockStatus, Heartbeat, RobotState, TeamState
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Bool, Header

pytestmark = pytest.mark.system
BEST_EFFORT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.BEST_EFFORT)
DEPTH_1 = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
BEST_EFFORT_LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                                 reliability=ReliabilityPolicy.BEST_EFFORT,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
NOT_RECEIVED = 'No messages will be received from it'


class Probe:
    """This test's rclpy node and executor, in a context of their own."""

    def __init__(self) -> None:
        """Start the context and the node."""
        self.context = Context()
        rclpy.init(context=self.context)
        self.node: Node = rclpy.create_node('qos_probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def stamp(self) -> Header:
        """Return a header stamped now (wall time: no sim here)."""
        return Header(stamp=self.node.get_clock().now().to_msg())

    def spin(self, seconds: float, until: object = None) -> bool:
        """Spin for ``seconds`` or until ``until()`` holds; return whether it held."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
            if until is not None and until():  # type: ignore[operator]
                return True
        return until is not None and bool(until())  # type: ignore[operator]

    def close(self) -> None:
        """Destroy the node and the context."""
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _wait_for_log(processes: Processes, process: subprocess.Popen[bytes], text: str,
                  timeout_s: float = 120.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and process.poll() is None:
        if text in processes.log(process):
            return True
        time.sleep(0.2)
    return text in processes.log(process)


def _warned(log: str, topic: str, policy: str) -> bool:
    return any(f"topic '{topic}', offering incompatible QoS" in line and NOT_RECEIVED in line
               and line.endswith(policy) for line in log.splitlines())


def test_other_qos_is_received_or_refused_in_one_clear_line(
        ros_domain: int, processes: Processes, tmp_path: Path) -> None:
    leader = processes.start('leader', [executable('leader_node', 'leader')])
    member = processes.start('member', [
        executable('member_node', 'member'), '--ros-args', '-r', '__ns:=/member_1',
        '-p', f'qtable_dir:={tmp_path}', '-p', 'camera_timeout:=600.0'])
    assert _wait_for_log(processes, member, 'ready in block'), processes.log(member)
    probe = Probe()
    try:
        states: list[TeamState] = []
        beats: list[Heartbeat] = []
        probe.node.create_subscription(TeamState, '/leader/team_state', states.append, 10)
        probe.node.create_subscription(Heartbeat, '/member_1/heartbeat', beats.append, 10)

        def robot(name: str) -> RobotState | None:
            found = [r for r in (states[-1].robots if states else []) if r.robot_name == name]
            return found[0] if found else None

        # The leader: best-effort and latched heartbeats are heard (member_3 works).
        for sequence, qos in enumerate((BEST_EFFORT, BEST_EFFORT_LATCHED, DEPTH_1), 1):
            beat = probe.node.create_publisher(Heartbeat, '/member_3/heartbeat', qos)
            assert probe.spin(30.0, lambda: beat.get_subscription_count() == 1)
            beat.publish(Heartbeat(header=probe.stamp(), robot_name='member_3',
                                   sequence=sequence, health=Heartbeat.HEALTH_OK, energy=0.9,
                                   partition=2, block=1))
            assert probe.spin(10.0, lambda: (r := robot('member_3')) is not None
                              and r.state == RobotState.STATE_WORKING
                              and r.reason == 'heard'), states[-1:]
            probe.node.destroy_publisher(beat)

        # Block reports: a best-effort publisher is refused in one warning, and a default
        # (volatile) one is heard without being told it is not.
        lossy = probe.node.create_publisher(BlockStatus, '/member_2/block_status', BEST_EFFORT)
        assert probe.spin(30.0, lambda: _warned(processes.log(leader), 'member_2/block_status',
                                                'RELIABILITY')), processes.log(leader)
        lossy.publish(BlockStatus(header=probe.stamp(), robot_name='member_2', partition=1,
                                  block=4, status=BlockStatus.STATUS_HAZARDOUS,
                                  confidence=0.9))
        assert not probe.spin(3.0, lambda: bool(states) and states[-1].partition_status[0]
                              == TeamState.PARTITION_HAZARDOUS), 'a best-effort report matched'
        probe.node.destroy_publisher(lossy)
        reports = probe.node.create_publisher(BlockStatus, '/member_3/block_status', DEPTH_1)
        assert probe.spin(30.0, lambda: reports.get_subscription_count() >= 1)
        reports.publish(BlockStatus(header=probe.stamp(), robot_name='member_3', partition=2,
                                    block=2, status=BlockStatus.STATUS_HAZARDOUS,
                                    confidence=0.9))
        assert probe.spin(10.0, lambda: bool(states) and states[-1].partition_status[1]
                          == TeamState.PARTITION_HAZARDOUS), states[-1:]
        assert "publisher on 'member_3/block_status' keeps no history" in processes.log(leader)

        # The member: latched and depth-1 battery readings are read; a best-effort one is
        # refused in one warning; a default publisher of destroyed is matched, not warned of.
        # A member uses its inputs at its camera frames' stamps (hrl_search_core.inbox): a
        # camera runs, as on a robot.
        camera = probe.node.create_publisher(Image, '/member_1/camera/image_raw', 10)
        green = bytes([90, 160, 90]) * (160 * 120)
        probe.node.create_timer(0.25, lambda: camera.publish(Image(
            header=probe.stamp(), encoding='rgb8', width=160, height=120, step=480,
            data=green)))
        for level, qos in ((0.61, LATCHED), (0.62, DEPTH_1)):
            battery = probe.node.create_publisher(BatteryState, '/member_1/battery', qos)
            assert probe.spin(30.0, lambda: battery.get_subscription_count() == 1)
            battery.publish(BatteryState(header=probe.stamp(), percentage=level, present=True))
            assert probe.spin(10.0, lambda: bool(beats) and abs(beats[-1].energy - level) < 1e-4)
            probe.node.destroy_publisher(battery)
        lossy_battery = probe.node.create_publisher(BatteryState, '/member_1/battery',
                                                    BEST_EFFORT)
        assert probe.spin(30.0, lambda: _warned(processes.log(member), 'battery', 'RELIABILITY'))
        lossy_battery.publish(BatteryState(header=probe.stamp(), percentage=0.5, present=True))
        assert not probe.spin(3.0, lambda: abs(beats[-1].energy - 0.5) < 1e-4)
        destroyed = probe.node.create_publisher(Bool, '/member_1/destroyed', DEPTH_1)
        assert probe.spin(30.0, lambda: destroyed.get_subscription_count() == 1)
        assert probe.spin(5.0, lambda: "publisher on 'destroyed' keeps no history" in
                          processes.log(member)), processes.log(member)
    finally:
        probe.close()
    for process in (leader, member):
        log = processes.log(process)
        # the only "not received" warnings are for the best-effort publishers
        refused = [line for line in log.splitlines() if NOT_RECEIVED in line]
        assert refused and all(re.search(r"topic '(/?member_2/block_status|battery)'", line)
                               and line.endswith('RELIABILITY') for line in refused), refused
        assert 'Traceback' not in log
