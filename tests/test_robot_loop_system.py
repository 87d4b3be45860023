"""
A real robot's loop (issue 11, item 3): one step per block, however fast frames come.

A member process gets a 30 Hz camera (a real rclpy publisher sending frames the sim's
world renders) and a pose at its start block's centre: it moves once, sends that move's
goal (the target block's centre in ``map``), and sends nothing more while no arrival is
reported; a pose at the goal is the arrival, and the next frame is a step again. The sim
reports each robot's pose in ``map`` at its block's centre, and a pose at the new block
after an executed move; told to wait for its clock's subscribers, it holds sim time at 0
until they are there. A member told its robot is destroyed after a move teaches that move
its fate and saves it with its table. A member reports with each frame the block it drives
into next (its claim), and does not drive into blocks its companions claimed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
import subprocess
import time

from geometry_msgs.msg import Point, Pose, PoseStamped
from harness import executable, Processes
from hrl_search_core.building import BlockId, Building, load_building
from hrl_search_core.map_frame import block_centre
from hrl_search_core.qtable_io import load_qtable_delta, read_header
from hrl_search_core.vocabulary import Move
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, MoveCommand
from hrl_search_ros.qos import REPORTS
from hrl_search_sim.conversions import image_to_msg
from hrl_search_sim.world import BurningBuildingWorld, WorldParams
import numpy as np
from numpy.typing import NDArray
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image
from std_msgs.msg import Bool, Header

pytestmark = pytest.mark.system
DEFAULT_QOS = 10
CAMERA_HZ = 30.0
DEADLINE_S = 90.0


class Probe:
    """A node of the test's own, in a context of its own, spun by :meth:`spin_for`."""

    def __init__(self) -> None:
        """Start the context and the node."""
        self.context = Context()
        rclpy.init(context=self.context)
        self.node: Node = rclpy.create_node('probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def header(self) -> Header:
        """Return a header stamped now (wall time: no sim here), frame map."""
        return Header(stamp=self.node.get_clock().now().to_msg(), frame_id='map')

    def wait_for(self, condition: Callable[[], bool], timeout_s: float = DEADLINE_S) -> bool:
        """Spin until ``condition`` holds or the timeout passes."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
            if condition():
                return True
        return condition()

    def spin_for(self, seconds: float) -> None:
        """Spin (timers and callbacks) for ``seconds``."""
        self.wait_for(lambda: False, seconds)

    def close(self) -> None:
        """Destroy the node and the context."""
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def pose_at(probe: Probe, xy: tuple[float, float]) -> PoseStamped:
    """Return a pose in map at ``xy``."""
    return PoseStamped(header=probe.header(), pose=Pose(position=Point(x=xy[0], y=xy[1])))


def start_member(processes: Processes, tmp_path: Path
                 ) -> tuple[Building, BlockId, NDArray[np.uint8], subprocess.Popen[bytes]]:
    """Start the paper building's member_1, not exploring; return what its camera shows."""
    building = load_building()
    world = BurningBuildingWorld(building, WorldParams())
    try:
        rgb = world.render('member_1')  # what the robot's camera shows in its start block
    finally:
        world.close()
    member = processes.start('member', [
        executable('member_node', 'member'), '--ros-args', '-r', '__ns:=/member_1',
        '-p', f'qtable_dir:={tmp_path}', '-p', 'epsilon:=0.0'])
    return building, building.robot('member_1').start, rgb, member


@dataclass
class MemberWires:
    """The probe's side of member_1: publishers of its inputs, what it sent so far."""

    camera: Publisher
    poses: Publisher
    orders: Publisher
    beats: list[Heartbeat] = field(default_factory=list)
    moves: list[MoveCommand] = field(default_factory=list)


def wire_member(node: Node) -> MemberWires:
    """Publish member_1's camera, pose and orders; hear its heartbeats and moves."""
    wires = MemberWires(
        node.create_publisher(Image, '/member_1/camera/image_raw', DEFAULT_QOS),
        node.create_publisher(PoseStamped, '/member_1/pose', DEFAULT_QOS),
        node.create_publisher(Assignment, '/member_1/assignment', DEFAULT_QOS))
    node.create_subscription(Heartbeat, '/member_1/heartbeat', wires.beats.append,
                             DEFAULT_QOS)
    node.create_subscription(MoveCommand, '/member_1/cmd_move', wires.moves.append,
                             DEFAULT_QOS)
    return wires


@dataclass
class WiredMember:
    """member_1's process and a probe wired to it (:func:`wired`)."""

    building: Building
    start: BlockId
    rgb: NDArray[np.uint8]
    """What its camera shows in its start block."""
    process: subprocess.Popen[bytes]
    probe: Probe
    wires: MemberWires


@pytest.fixture
def wired(processes: Processes, tmp_path: Path) -> Iterator[WiredMember]:
    """Start member_1 (:func:`start_member`) and a probe wired to it; close the probe after."""
    building, start, rgb, member = start_member(processes, tmp_path)
    probe = Probe()
    try:
        yield WiredMember(building, start, rgb, member, probe, wire_member(probe.node))
    finally:
        probe.close()


def test_a_30_hz_camera_gives_one_move_per_block(
        processes: Processes, wired: WiredMember) -> None:
    building, start, rgb, member, probe = (wired.building, wired.start, wired.rgb,
                                           wired.process, wired.probe)
    node, wires = probe.node, wired.wires
    camera, poses, orders, beats, moves = (wires.camera, wires.poses, wires.orders,
                                           wires.beats, wires.moves)
    goals: list[PoseStamped] = []
    reports: list[BlockStatus] = []
    node.create_subscription(PoseStamped, '/member_1/goal_pose', goals.append, DEFAULT_QOS)
    node.create_subscription(BlockStatus, '/member_1/block_status', reports.append,
                             REPORTS)
    assert probe.wait_for(lambda: camera.get_subscription_count() > 0
                          and orders.get_subscription_count() > 0 and bool(beats)), \
        processes.log(member)
    # Searching its partition (before the first order a robot stays), at its start block.
    orders.publish(Assignment(header=probe.header(), robot_name='member_1',
                              partition=start[0], mode=Assignment.MODE_ACTIVE))
    assert probe.wait_for(lambda: beats[-1].assigned_partition == start[0])
    here = pose_at(probe, block_centre(building, start))
    poses.publish(here)
    sent = 0

    def frame() -> None:
        nonlocal sent
        camera.publish(image_to_msg(rgb, probe.header().stamp, 'member_1/camera'))
        sent += 1

    def pose() -> None:  # the robot stays where it is: 10 Hz poses of its start block
        here.header = probe.header()
        poses.publish(here)

    node.create_timer(1.0 / CAMERA_HZ, frame)
    pose_timer = node.create_timer(0.1, pose)
    assert probe.wait_for(lambda: any(m.action != Move.STAY for m in moves), 30.0), moves
    first = len(moves)
    probe.spin_for(5.0)  # 150 frames; no arrival reported
    assert sent >= 5.0 * CAMERA_HZ * 0.8, sent
    assert [m.action for m in moves[first - 1:]] == [moves[first - 1].action], \
        'no step while the move is underway'
    target = building.move(start, Move(moves[-1].action))
    assert target != start
    assert len(goals) == 1 and goals[0].header.frame_id == 'map'
    assert (goals[0].pose.position.x, goals[0].pose.position.y) == block_centre(
        building, target)
    # Its reports claim that block: at the order's look, as meant; then as underway.
    claims = [(r.claim_partition, r.claim_block, r.claim_underway) for r in reports]
    assert claims[-1] == (*target, True), claims
    assert (*target, False) in claims[:-1], claims

    # The robot arrives (its pose at the goal): the next frame is a step again.
    node.destroy_timer(pose_timer)
    poses.publish(pose_at(probe, block_centre(building, target)))
    assert probe.wait_for(lambda: len(moves) > first, 10.0), processes.log(member)
    assert probe.wait_for(lambda: bool(beats) and (beats[-1].partition,
                                                   beats[-1].block) == target)
    assert member.poll() is None, processes.log(member)
    assert processes.stop(member, timeout_s=60.0) == 0, processes.log(member)
    assert 'Traceback' not in processes.log(member)


def test_a_destroyed_member_teaches_its_last_move_its_fate_and_saves_it(
        processes: Processes, wired: WiredMember, tmp_path: Path) -> None:
    building, start, rgb, member, probe = (wired.building, wired.start, wired.rgb,
                                           wired.process, wired.probe)
    node, wires = probe.node, wired.wires
    camera, poses, orders, moves = wires.camera, wires.poses, wires.orders, wires.moves
    destroyed = node.create_publisher(Bool, '/member_1/destroyed', DEFAULT_QOS)
    assert probe.wait_for(lambda: camera.get_subscription_count() > 0
                          and destroyed.get_subscription_count() > 0
                          and orders.get_subscription_count() > 0), processes.log(member)
    orders.publish(Assignment(header=probe.header(), robot_name='member_1',
                              partition=start[0], mode=Assignment.MODE_ACTIVE))
    probe.spin_for(1.0)  # the order is used by its stamp

    deadline = time.monotonic() + DEADLINE_S
    while not any(m.action != Move.STAY for m in moves):  # frames at its start block
        assert time.monotonic() < deadline and member.poll() is None, processes.log(member)
        poses.publish(pose_at(probe, block_centre(building, start)))
        camera.publish(image_to_msg(rgb, probe.header().stamp, 'member_1/camera'))
        probe.spin_for(0.1)
    target = building.move(start, Move(next(m.action for m in moves if m.action != Move.STAY)))
    # It arrives, and the fire destroys it before its first frame there.
    poses.publish(pose_at(probe, block_centre(building, target)))
    probe.spin_for(1.0)
    destroyed.publish(Bool(data=True))
    assert probe.wait_for(lambda: 'is destroyed' in processes.log(member), 30.0)
    log = processes.log(member)
    assert 'its last action in this block learns it (TD error -' in log, log
    assert processes.stop(member, timeout_s=60.0) == 0, log
    header = read_header(tmp_path / 'member_1.npz')
    saved = load_qtable_delta(tmp_path / 'member_1.npz', 'member', header['base'],
                              header['sizes'])
    assert len(saved.rows) >= 1, 'the learnt row is saved with the table'


def test_the_sim_reports_each_pose_in_map_at_its_block_centre(processes: Processes) -> None:
    building = load_building()
    sim = processes.start('sim', [executable('hrl_search_sim', 'sim'), '--ros-args',
                                  '-p', 'move_duration:=1.0', '-p', 'real_time_factor:=4.0'])
    probe = Probe()
    try:
        node = probe.node
        seen: dict[str, list[PoseStamped]] = {name: [] for name in building.robot_names}
        for name in building.robot_names:
            node.create_subscription(PoseStamped, f'/{name}/pose', seen[name].append,
                                     DEFAULT_QOS)
        assert probe.wait_for(lambda: all(seen.values())), processes.log(sim)
        for name, poses in seen.items():
            pose = poses[-1]
            assert pose.header.frame_id == 'map'
            assert (pose.pose.position.x, pose.pose.position.y) == block_centre(
                building, building.robot(name).start)
        moves = node.create_publisher(MoveCommand, '/member_1/cmd_move', DEFAULT_QOS)
        assert probe.wait_for(lambda: moves.get_subscription_count() > 0)
        start = building.robot('member_1').start
        target = building.move(start, Move.BACK)
        assert target != start
        moves.publish(MoveCommand(robot_name='member_1', action=int(Move.BACK)))
        arrived = block_centre(building, target)
        assert probe.wait_for(lambda: (seen['member_1'][-1].pose.position.x,
                                       seen['member_1'][-1].pose.position.y) == arrived,
                              30.0), processes.log(sim)
    finally:
        probe.close()
    assert processes.stop(sim, timeout_s=30.0) == 0, processes.log(sim)


def test_the_sim_holds_time_at_zero_until_its_clock_has_the_subscribers_it_waits_for(
        processes: Processes) -> None:
    sim = processes.start('sim', [executable('hrl_search_sim', 'sim'), '--ros-args',
                                  '-p', 'wait_for_clock_subscribers:=2'])
    probe = Probe()
    try:
        node = probe.node
        first: list[float] = []
        second: list[float] = []

        def keeper(times: list[float]) -> Callable[[Clock], None]:
            return lambda m: times.append(m.clock.sec + m.clock.nanosec * 1e-9)

        node.create_subscription(Clock, '/clock', keeper(first), DEFAULT_QOS)
        assert probe.wait_for(lambda: len(first) > 10), processes.log(sim)
        probe.spin_for(1.0)  # one subscriber of two: time stays 0, repeated
        assert set(first) == {0.0}, sorted(set(first))[:5]
        node.create_subscription(Clock, '/clock', keeper(second), DEFAULT_QOS)
        assert probe.wait_for(lambda: second and second[-1] > 1.0, 30.0), processes.log(sim)
        assert 'sim time runs: 2 of 2 clock subscribers' in processes.log(sim)
    finally:
        probe.close()
    assert processes.stop(sim, timeout_s=30.0) == 0, processes.log(sim)


def test_a_move_starts_command_delay_after_its_stamp_however_soon_it_comes(
        processes: Processes) -> None:
    # A fixed reaction time, not the delivery time: the run repeats on a loaded machine.
    building = load_building()
    sim = processes.start('sim', [
        executable('hrl_search_sim', 'sim'), '--ros-args', '-p', 'move_duration:=1.0',
        '-p', 'real_time_factor:=4.0', '-p', 'command_delay:=2.0'])
    probe = Probe()
    try:
        node = probe.node
        clock: list[float] = []
        poses: list[PoseStamped] = []
        node.create_subscription(Clock, '/clock', lambda m: clock.append(
            m.clock.sec + m.clock.nanosec * 1e-9), DEFAULT_QOS)
        node.create_subscription(PoseStamped, '/member_1/pose', poses.append, DEFAULT_QOS)
        moves = node.create_publisher(MoveCommand, '/member_1/cmd_move', DEFAULT_QOS)
        assert probe.wait_for(lambda: bool(clock) and clock[-1] > 1.0 and bool(poses)
                              and moves.get_subscription_count() > 0), processes.log(sim)
        start = building.robot('member_1').start
        target = building.move(start, Move.BACK)
        stamp_s = clock[-1]
        command = MoveCommand(robot_name='member_1', action=int(Move.BACK))
        command.header.stamp.sec = int(stamp_s)
        command.header.stamp.nanosec = int(round((stamp_s - int(stamp_s)) * 1e9))
        moves.publish(command)
        arrived = block_centre(building, target)

        def arrival() -> PoseStamped | None:
            return next((p for p in poses if (p.pose.position.x, p.pose.position.y)
                         == arrived), None)

        assert probe.wait_for(lambda: arrival() is not None, 30.0), processes.log(sim)
        pose = arrival()
        assert pose is not None
        at_s = pose.header.stamp.sec + pose.header.stamp.nanosec * 1e-9
        # Starts at stamp + 2.0 (the next tick, 0.08 s of sim time apart), takes 1.0.
        assert stamp_s + 3.0 <= at_s < stamp_s + 3.0 + 0.2, (stamp_s, at_s)
    finally:
        probe.close()
    assert processes.stop(sim, timeout_s=30.0) == 0, processes.log(sim)


def test_a_member_leaves_the_blocks_its_companions_claimed_to_them(
        processes: Processes, wired: WiredMember) -> None:
    building, start, rgb, member, probe = (wired.building, wired.start, wired.rgb,
                                           wired.process, wired.probe)
    node, wires = probe.node, wired.wires
    companions = {name: node.create_publisher(BlockStatus, f'/{name}/block_status',
                                              REPORTS)
                  for name in ('member_2', 'member_3')}
    assert probe.wait_for(lambda: wires.camera.get_subscription_count() > 0
                          and bool(wires.beats)
                          and all(p.get_subscription_count() > 0
                                  for p in companions.values())), processes.log(member)
    # Every block next to member_1's start is claimed, by a move underway, by another
    # robot, each reporting from a block of its own.
    around = sorted({building.move(start, move) for move in Move} - {start})
    assert len(around) == len(companions), around
    sequence = 0

    def claim(name: str, there: BlockId, claimed: BlockId | None) -> None:
        nonlocal sequence
        companions[name].publish(BlockStatus(
            header=probe.header(), robot_name=name, partition=there[0], block=there[1],
            status=BlockStatus.STATUS_FRIENDLY, confidence=0.9,
            claim_partition=claimed[0] if claimed else 0,
            claim_block=claimed[1] if claimed else 0, claim_underway=claimed is not None,
            sequence=sequence))
        sequence += 1

    for name, block, there in zip(companions, around, [(2, 1), (2, 2)]):
        claim(name, there, block)
    wires.orders.publish(Assignment(header=probe.header(), robot_name='member_1',
                                    partition=start[0], mode=Assignment.MODE_ACTIVE))
    assert probe.wait_for(lambda: wires.beats[-1].assigned_partition == start[0])
    here = pose_at(probe, block_centre(building, start))

    def frame() -> None:
        wires.camera.publish(image_to_msg(rgb, probe.header().stamp, 'member_1/camera'))
        here.header = probe.header()
        wires.poses.publish(here)

    node.create_timer(1.0 / 10.0, frame)
    assert probe.wait_for(lambda: len(wires.moves) >= 10, 30.0), processes.log(member)

    def leaves(m: MoveCommand) -> bool:
        return building.move(start, Move(m.action)) != start

    assert not any(leaves(m) for m in wires.moves), 'it waits while both are claimed'
    # The companions arrive elsewhere and claim nothing more: member_1 moves.
    for name, there in zip(companions, [(2, 3), (2, 4)]):
        claim(name, there, None)
    assert probe.wait_for(lambda: any(leaves(m) for m in wires.moves), 30.0), \
        processes.log(member)
    assert member.poll() is None, processes.log(member)
    assert processes.stop(member, timeout_s=60.0) == 0, processes.log(member)
