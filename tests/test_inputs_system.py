"""
The nodes' inputs: standard publishers connect, bad input is dropped, bad setup exits.

A message from a default publisher is received; bad input is dropped and counted; a bad
configuration is one clear line and exit code 2.

Every probe publisher here uses rclpy's default QoS (``10``: reliable, volatile, no deadline),
as a bridge, a C++ driver or a hand-made publisher would.
"""

from __future__ import annotations

from collections.abc import Callable
import math
from pathlib import Path
import subprocess
import time
from typing import Any

from builtin_interfaces.msg import Time
from harness import executable, Processes, ROOT
from hrl_search_msgs.msg import (
    Assignment, BlockStatus, Heartbeat, MoveCommand, RobotState, TeamState)
from leader_node.leader import CHECKS_PER_HEARTBEAT, LeaderNode
from rcl_interfaces.srv import GetParameters, SetParameters
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Bool, Header

pytestmark = pytest.mark.system
DEFAULT_QOS = 10
DEADLINE_S = 60.0


class Spinner:
    """A probe node and its executor in a context of their own."""

    def __init__(self, *nodes: Callable[[Context], Node]) -> None:
        """Start a context with the probe and the given nodes."""
        self.context = Context()
        rclpy.init(context=self.context)
        self.probe = rclpy.create_node('probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.probe)
        self.nodes = [make(self.context) for make in nodes]
        for node in self.nodes:
            self.executor.add_node(node)

    def stamp(self) -> Header:
        """Return a header stamped now (wall time: these nodes run without a sim)."""
        return Header(stamp=self.probe.get_clock().now().to_msg())

    def wait_for(self, condition: Callable[[], bool], timeout_s: float = DEADLINE_S) -> bool:
        """Spin until ``condition`` holds or the timeout passes."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
            if condition():
                return True
        return condition()

    def close(self) -> None:
        """Destroy the nodes and the context."""
        for node in self.nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def test_the_leader_takes_default_publishers_and_drops_bad_input(ros_domain: int) -> None:
    spin = Spinner(lambda context: LeaderNode(context=context))
    try:
        leader = spin.nodes[0]
        assert isinstance(leader, LeaderNode)
        beats = spin.probe.create_publisher(Heartbeat, '/member_1/heartbeat', DEFAULT_QOS)
        reports = spin.probe.create_publisher(BlockStatus, '/member_1/block_status',
                                              DEFAULT_QOS)
        states: list[TeamState] = []
        spin.probe.create_subscription(TeamState, '/leader/team_state', states.append,
                                       DEFAULT_QOS)
        assert spin.wait_for(lambda: beats.get_subscription_count() > 0
                             and reports.get_subscription_count() > 0)

        def beat(**fields: object) -> Heartbeat:
            message = Heartbeat(header=spin.stamp(), robot_name='member_1', sequence=1,
                                health=Heartbeat.HEALTH_OK, energy=0.9, partition=1, block=1)
            for name, value in fields.items():
                setattr(message, name, value)
            return message

        bad = [beat(robot_name='member_2'), beat(health=9), beat(energy=1.5),
               beat(energy=-0.5), beat(partition=3, block=1), beat(mode=7),
               beat(assigned_partition=9), beat(header=Header()), Heartbeat(),
               beat(header=Header(stamp=Time(sec=2_000_000_000)))]
        for message in bad:
            beats.publish(message)
        reports.publish(BlockStatus(header=spin.stamp(), robot_name='member_1', partition=1,
                                    block=8, status=1, confidence=0.9))
        reports.publish(BlockStatus(header=spin.stamp(), robot_name='member_1', partition=1,
                                    block=2, status=7, confidence=0.9))
        reports.publish(BlockStatus(header=spin.stamp(), robot_name='member_1', partition=1,
                                    block=2, status=1, confidence=math.nan))
        assert spin.wait_for(lambda: leader.dropped.total == len(bad) + 3), leader.dropped.counts
        assert leader.team.robots['member_1'].last_heard_s is None
        assert {'heartbeat.robot_name', 'heartbeat.energy', 'heartbeat.header.stamp',
                'block_status.status', 'block_status.confidence'} <= set(leader.dropped.counts)

        # A heartbeat and a report from default publishers count.
        good = beat(energy=math.nan, sequence=2)
        beats.publish(good)
        reports.publish(BlockStatus(header=spin.stamp(), robot_name='member_1', partition=1,
                                    block=2, status=BlockStatus.STATUS_HAZARDOUS,
                                    confidence=0.9))
        assert spin.wait_for(lambda: bool(states) and states[-1].robots[0].state ==
                             RobotState.STATE_WORKING and states[-1].partition_status[0] ==
                             TeamState.PARTITION_HAZARDOUS), states[-1:]
        beats.publish(good)  # the same beat again: a duplicate
        assert spin.wait_for(lambda: leader.dropped.counts['heartbeat.sequence'] == 1)
    finally:
        spin.close()


def wait_for_log(processes: Processes, process: subprocess.Popen[bytes], text: str,
                 timeout_s: float = 120.0) -> bool:
    """Wait until the process has printed ``text``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and process.poll() is None:
        if text in processes.log(process):
            return True
        time.sleep(0.2)
    return text in processes.log(process)


def test_a_member_takes_default_publishers_and_survives_bad_input(
        ros_domain: int, processes: Processes, tmp_path: Path) -> None:
    member = processes.start('member', [
        executable('member_node', 'member'), '--ros-args', '-r', '__ns:=/member_1',
        '-p', f'qtable_dir:={tmp_path}'])
    assert wait_for_log(processes, member, 'ready in block'), processes.log(member)
    spin = Spinner()
    try:
        probe = spin.probe
        team = probe.create_publisher(TeamState, '/member_1/team_state', DEFAULT_QOS)
        orders = probe.create_publisher(Assignment, '/member_1/assignment', DEFAULT_QOS)
        battery = probe.create_publisher(BatteryState, '/member_1/battery', DEFAULT_QOS)
        camera = probe.create_publisher(Image, '/member_1/camera/image_raw', DEFAULT_QOS)
        beats: list[Heartbeat] = []
        moves: list[MoveCommand] = []
        probe.create_subscription(Heartbeat, '/member_1/heartbeat', beats.append, DEFAULT_QOS)
        probe.create_subscription(MoveCommand, '/member_1/cmd_move', moves.append, DEFAULT_QOS)
        assert spin.wait_for(lambda: all(p.get_subscription_count() > 0 for p in (
            team, orders, battery, camera)) and bool(beats))

        # The team state that stopped every member (issue 12), and other bad input; then
        # good input from the same default publishers, which must arrive and count.
        bad_and_good: list[tuple[Any, Any]] = [
            (team, TeamState(header=spin.stamp(), robots=[RobotState(
                robot_name='member_2', state=RobotState.STATE_WORKING, partition=3)],
                partition_status=[0, 0], goal_achieved=[False, False])),
            (team, TeamState()),
            (orders, Assignment(header=spin.stamp(), robot_name='member_1', partition=5)),
            (orders, Assignment(header=spin.stamp(), robot_name='member_2', partition=1)),
            (battery, BatteryState(header=spin.stamp(), percentage=math.nan, present=True)),
            (battery, BatteryState(header=spin.stamp(), percentage=-1.0, present=True)),
            (camera, Image(encoding='mono16', width=4, height=4, step=8, data=bytes(32))),
            (camera, Image(encoding='rgb8', width=4, height=4, step=12, data=bytes(7))),
            (team, TeamState(header=spin.stamp(), robots=[RobotState(
                robot_name='member_2', state=RobotState.STATE_WORKING, partition=2)],
                partition_status=[0, 0], goal_achieved=[False, False])),
            (battery, BatteryState(header=spin.stamp(), percentage=0.75, present=True)),
            (orders, Assignment(header=spin.stamp(), robot_name='member_1', partition=2,
                                mode=Assignment.MODE_ACTIVE)),
            (camera, Image(header=spin.stamp(), encoding='rgb8', width=160, height=120,
                           step=480, data=bytes([90, 160, 90]) * (160 * 120)))]
        for publisher, message in bad_and_good:
            publisher.publish(message)
            spin.wait_for(lambda: False, 0.3)  # the member keeps only the latest of a burst
        assert spin.wait_for(lambda: bool(beats) and beats[-1].assigned_partition == 2
                             and beats[-1].mode == Heartbeat.MODE_ACTIVE
                             and abs(beats[-1].energy - 0.75) < 1e-6), beats[-1:]
        assert spin.wait_for(lambda: len(moves) >= 1), processes.log(member)  # a step sent
        assert member.poll() is None, processes.log(member)
    finally:
        spin.close()
    assert processes.stop(member, timeout_s=60.0) == 0, processes.log(member)
    log = processes.log(member)
    assert 'dropped 8 malformed messages' in log, log
    for field in ('team_state.robots[0].partition', 'team_state.partition_status',
                  'assignment.partition', 'assignment.robot_name', 'battery.percentage'):
        assert field in log, log
    assert 'Traceback' not in log


def test_destruction_is_its_own_signal_not_battery_present(
        ros_domain: int, processes: Processes, tmp_path: Path) -> None:
    member = processes.start('member', [
        executable('member_node', 'member'), '--ros-args', '-r', '__ns:=/member_1',
        '-p', f'qtable_dir:={tmp_path}'])
    assert wait_for_log(processes, member, 'ready in block'), processes.log(member)
    spin = Spinner()
    try:
        probe = spin.probe
        battery = probe.create_publisher(BatteryState, '/member_1/battery', DEFAULT_QOS)
        destroyed = probe.create_publisher(Bool, '/member_1/destroyed', DEFAULT_QOS)
        beats: list[Heartbeat] = []
        probe.create_subscription(Heartbeat, '/member_1/heartbeat', beats.append, DEFAULT_QOS)
        assert spin.wait_for(lambda: battery.get_subscription_count() > 0
                             and destroyed.get_subscription_count() > 0 and bool(beats))
        # A default driver's reading: present = false (the field's default).
        battery.publish(BatteryState(header=spin.stamp(), percentage=0.6))
        assert spin.wait_for(lambda: abs(beats[-1].energy - 0.6) < 1e-6), beats[-1:]
        heard = len(beats)
        assert spin.wait_for(lambda: len(beats) >= heard + 4, 10.0), 'the member fell silent'
        destroyed.publish(Bool(data=True))
        assert wait_for_log(processes, member, 'is destroyed', 30.0), processes.log(member)
        spin.wait_for(lambda: False, 1.0)  # a beat already on its way may still arrive
        silent_from = len(beats)
        spin.wait_for(lambda: False, 3.0)
        assert len(beats) == silent_from, 'a destroyed member still beats'
    finally:
        spin.close()
    assert processes.stop(member, timeout_s=60.0) == 0, processes.log(member)


CROWD = ROOT / 'src' / 'hrl_search_core' / 'test' / 'buildings' / 'crowd.yaml'
BIG_ROOMS = CROWD.with_name('big_rooms.yaml')


@pytest.mark.parametrize('command, named', [
    (['leader_node', 'leader', '-p', 'building_file:=/no/such/building.yaml'],
     'building_file'),
    (['leader_node', 'leader', '-p', 'heartbeat_timeout:=-1.0'], 'heartbeat_timeout'),
    (['member_node', 'member', '-r', '__ns:=/nobody'], 'robot_name'),
    (['member_node', 'member', '-r', '__ns:=/fleet/member_1', '-p', 'robot_name:=robot_a'],
     'robot_a'),
    (['member_node', 'member', '-r', '__ns:=/member_1', '-p', 'learning_rule:=eq9'],
     'learning_rule'),
    (['hrl_search_sim', 'sim', '-p', 'building_file:=/no/such.yaml'], 'building_file'),
    # a team too large for the leader MDP even lumped: refused before anything is allocated
    (['leader_node', 'leader', '-p', f'building_file:={CROWD}'], 'policy:=greedy'),
    (['leader_node', 'leader', '-p', 'policy:=best'], 'policy must be one of'),
    # rooms too large for the member MDP: the same, before solving
    (['member_node', 'member', '-r', '__ns:=/member_1', '-p', f'building_file:={BIG_ROOMS}'],
     'split the partitions'),
    (['leader_node', 'leader', '--params-file', '/no/such/params.yaml'], 'params.yaml'),
    (['leader_node', 'leader', '-p', 'heartbeat_timeout:=two'], 'heartbeat_timeout'),
    # a world-readable key file (any such file: the mode is checked before the content)
    (['leader_node', 'leader', '-p', 'team_key_file:=/etc/hostname'], 'chmod 600'),
    (['member_node', 'member', '-r', '__ns:=/member_1', '-p', 'team_key_file:=/etc/hostname'],
     'chmod 600'),
])
def test_a_bad_configuration_is_one_line_and_exit_code_2(
        ros_domain: int, tmp_path: Path, command: list[str], named: str) -> None:
    package, name, *ros_args = command
    result = subprocess.run([executable(package, name), '--ros-args', *ros_args],
                            capture_output=True, text=True, timeout=120)
    output = result.stdout + result.stderr
    assert result.returncode == 2, output
    assert 'Traceback' not in output and named in output, output
    assert len([line for line in output.splitlines() if 'cannot start' in line]) == 1, output


def set_parameters(spin: Spinner, node: str, **values: Any) -> list[tuple[bool, str]]:
    """Call ``<node>/set_parameters`` (the service ``ros2 param set`` calls)."""
    client = spin.probe.create_client(SetParameters, f'{node}/set_parameters')
    assert spin.wait_for(client.service_is_ready), f'no {node}/set_parameters'
    future = client.call_async(SetParameters.Request(parameters=[
        Parameter(name, value=value).to_parameter_msg() for name, value in values.items()]))
    assert spin.wait_for(future.done)
    spin.probe.destroy_client(client)
    return [(r.successful, r.reason) for r in future.result().results]


def get_parameter(spin: Spinner, node: str, name: str) -> Any:
    """Call ``<node>/get_parameters`` for one parameter; return its value."""
    client = spin.probe.create_client(GetParameters, f'{node}/get_parameters')
    assert spin.wait_for(client.service_is_ready)
    future = client.call_async(GetParameters.Request(names=[name]))
    assert spin.wait_for(future.done)
    spin.probe.destroy_client(client)
    return parameter_value_to_python(future.result().values[0])


def test_run_time_parameters_are_checked_and_applied_over_the_service(
        ros_domain: int, processes: Processes, tmp_path: Path) -> None:
    member = processes.start('member', [
        executable('member_node', 'member'), '--ros-args', '-r', '__ns:=/member_1',
        '-p', f'qtable_dir:={tmp_path}'])
    spin = Spinner(lambda context: LeaderNode(context=context))
    try:
        leader = spin.nodes[0]
        assert isinstance(leader, LeaderNode)
        # Applied: the decision timer is re-created with the new period, the team's timeout
        # follows the parameter.
        assert set_parameters(spin, '/leader', decision_period=0.25,
                              heartbeat_timeout=3.0) == [(True, ''), (True, '')]
        assert leader._decision_timer.timer_period_ns == 250_000_000
        assert leader.team.config.heartbeat_timeout_s == 3.0
        # Refused: a check across parameters, a range, a read-only parameter.
        [(ok, reason)] = set_parameters(spin, '/leader', heartbeat_period=5.0)
        assert not ok and 'heartbeat_timeout' in reason, reason
        [(ok, reason)] = set_parameters(spin, '/leader', decision_period=-1.0)
        assert not ok
        [(ok, reason)] = set_parameters(spin, '/leader', policy='mdp')
        assert not ok and 'read-only' in reason, reason
        # unchanged: the silence check runs CHECKS_PER_HEARTBEAT times a 0.5 s period
        assert leader._check_timer.timer_period_ns == 500_000_000 // CHECKS_PER_HEARTBEAT
        assert set_parameters(spin, '/leader', heartbeat_period=0.4) == [(True, '')]
        assert leader._check_timer.timer_period_ns == 400_000_000 // CHECKS_PER_HEARTBEAT

        assert wait_for_log(processes, member, 'ready in block'), processes.log(member)
        assert set_parameters(spin, '/member_1/member', min_confidence=0.9, epsilon=0.2) == [
            (True, ''), (True, '')]
        assert get_parameter(spin, '/member_1/member', 'min_confidence') == 0.9
        [(ok, reason)] = set_parameters(spin, '/member_1/member', learning_rule='eq7')
        assert not ok and 'read-only' in reason, reason
        assert wait_for_log(processes, member, 'parameter min_confidence := 0.9', 10.0)
    finally:
        spin.close()
    assert processes.stop(member, timeout_s=60.0) == 0, processes.log(member)
