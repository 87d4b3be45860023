"""
System test of the team's authentication: a node on the domain without the key steers nothing.

A real leader and member run with a team key, on the sim time of a /clock publisher (no sim:
heartbeats and orders are what is attacked). An intruder without the key publishes, at a high
rate, heartbeats that would fail member_1 (a fault) and revive member_2 (not running, so
never working), block reports that would make partition 2 hazardous, and orders that
would send member_1 to standby; it also replays an order the leader signed. None of it
changes the leader's team state or the member's order; the nodes count the drops by field.
A block report signed with the key, sent last, is accepted: the check is not vacuous.
"""

from __future__ import annotations

from collections.abc import Callable
import os
from pathlib import Path
import sys
import time

from harness import executable, Processes, SUPPORT
from hrl_search_core.building import load_building
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, RobotState, TeamState
from hrl_search_ros.auth import make_key_file, read_key_file, TeamAuth
from hrl_search_ros.stamps import seconds_to_time
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header

pytestmark = pytest.mark.system

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
BUILDING = load_building()
HAZARD_PARTITION = 2
HAZARD_BLOCK = 1
INTRUDER_PERIOD_S = 0.1
"""Wall time between two rounds of forged messages: each topic gets 20 a second, ten times
a heartbeat's rate (sim time at 2x). Authentication stops forgery, not floods: a flood of a
topic evicts real messages from the receiver's queue (docs/reliability.md)."""


class Watcher(Node):
    """On sim time: record the team state, member_1's heartbeats and the leader's orders."""

    def __init__(self, context: Context, auth: TeamAuth) -> None:
        super().__init__('watcher', context=context,
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
        self._auth = auth
        self.team: TeamState | None = None
        self.beats: list[Heartbeat] = []
        self.orders: list[Assignment] = []
        self.create_subscription(TeamState, '/leader/team_state', self._on_team, LATCHED)
        self.create_subscription(Heartbeat, '/member_1/heartbeat', self._on_beat, 10)
        self.create_subscription(Assignment, '/member_1/assignment', self._on_order, LATCHED)
        self.heartbeat = {name: self.create_publisher(Heartbeat, f'/{name}/heartbeat', 10)
                          for name in ('member_1', 'member_2')}
        self.report = self.create_publisher(BlockStatus, '/member_1/block_status', 10)
        self.order = self.create_publisher(Assignment, '/member_1/assignment', 10)

    def _on_team(self, message: TeamState) -> None:
        self.team = message

    def _on_order(self, message: Assignment) -> None:
        if self._signed(message):  # not our own intruding order, echoed back
            self.orders.append(message)

    def _on_beat(self, message: Heartbeat) -> None:
        if self._signed(message):  # the member's own, not ours
            self.beats.append(message)

    def _signed(self, message: Assignment | Heartbeat) -> bool:
        try:
            self._auth.verify(message)
        except ValueError:
            return False
        return True

    def now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def state_of(self, robot: str) -> int | None:
        if self.team is None:
            return None
        return next(r.state for r in self.team.robots if r.robot_name == robot)


def _intrude(watcher: Watcher, count: int) -> None:
    """Publish one round of forged messages (no key: unsigned, or signed with another key)."""
    stamp = seconds_to_time(watcher.now_s())
    other = TeamAuth(os.urandom(32))
    for sign in (lambda m: m, other.sign):
        watcher.heartbeat['member_1'].publish(sign(Heartbeat(
            header=Header(stamp=stamp), robot_name='member_1', sequence=10**6 + count,
            health=Heartbeat.HEALTH_FAULT, fault=Heartbeat.FAULT_OTHER, energy=0.5,
            assigned_partition=1)))
        watcher.heartbeat['member_2'].publish(sign(Heartbeat(
            header=Header(stamp=stamp), robot_name='member_2', sequence=count,
            health=Heartbeat.HEALTH_OK, energy=0.9, assigned_partition=2)))
        watcher.report.publish(sign(BlockStatus(
            header=Header(stamp=stamp), robot_name='member_1', partition=HAZARD_PARTITION,
            block=HAZARD_BLOCK, status=BlockStatus.STATUS_HAZARDOUS, confidence=1.0,
            sequence=10**6 + count)))
        watcher.order.publish(sign(Assignment(
            header=Header(stamp=stamp), robot_name='member_1', partition=0,
            mode=Assignment.MODE_STANDBY, reason=Assignment.REASON_FAULT,
            sequence=10**6 + count, detail='intruder')))


def _dropped(log: str) -> str:
    return next((line for line in log.splitlines() if 'malformed messages:' in line), '')


def test_an_intruder_without_the_key_steers_nothing(
        processes: Processes, tmp_path: Path) -> None:
    key_file = tmp_path / 'team.key'
    make_key_file(key_file)
    auth = TeamAuth(read_key_file(key_file))
    keyed = ['-p', 'use_sim_time:=true', '-p', f'team_key_file:={key_file}']
    processes.start('clock', [sys.executable, str(SUPPORT / 'clock.py'), '2.0'])
    leader = processes.start('leader', [executable('leader_node', 'leader'), '--ros-args',
                                        *keyed])
    member = processes.start('member_1', [
        executable('member_node', 'member'), '--ros-args', '-r', '__ns:=/member_1', *keyed,
        '-p', 'camera_timeout:=600.0', '-p', f'qtable_dir:={tmp_path}'])
    context = Context()
    rclpy.init(context=context)
    watcher = Watcher(context, auth)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(watcher)

    def wait_for(condition: Callable[[], bool], timeout_s: float,
                 each: Callable[[], None] = lambda: None) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not condition():
            executor.spin_once(timeout_sec=0.02)
            each()
        return condition()

    try:
        settled = wait_for(lambda: watcher.state_of('member_1') == RobotState.STATE_WORKING
                           and bool(watcher.orders), 120.0)
        assert settled, processes.log(leader) + processes.log(member)
        silent_state = watcher.state_of('member_2')
        assert silent_state != RobotState.STATE_WORKING
        status_before = list(watcher.team.partition_status)
        first_order = watcher.orders[-1]
        rounds = [0]
        last = [0.0]

        def intrude() -> None:
            if time.monotonic() - last[0] >= INTRUDER_PERIOD_S:
                last[0] = time.monotonic()
                rounds[0] += 1
                # Rounds alternate: the member keeps only the latest order of a burst, so a
                # replay sent right after the forged orders would hide them.
                if rounds[0] % 2:
                    _intrude(watcher, rounds[0])
                else:
                    watcher.order.publish(first_order)  # a replay of the leader's own order

        # 10 s of sim time (several heartbeat timeouts) under attack
        start = watcher.now_s()
        wait_for(lambda: watcher.now_s() > start + 10.0, 60.0, intrude)
        assert rounds[0] >= 30
        assert watcher.state_of('member_1') == RobotState.STATE_WORKING, processes.log(leader)
        assert watcher.state_of('member_2') == silent_state
        assert list(watcher.team.partition_status) == status_before
        attacked = [b for b in watcher.beats if b.header.stamp.sec >= start + 1.0]
        assert len(attacked) >= 3  # the watcher, flooding, loses some of them
        ordered = {order.partition for order in watcher.orders}
        moved = [(b.sequence, b.mode, b.assigned_partition, b.health) for b in attacked
                 if b.mode != Heartbeat.MODE_ACTIVE or b.assigned_partition not in ordered]
        assert not moved, (moved, ordered, processes.log(member))

        # the control: the same report, signed with the team key, is accepted
        def signed_report() -> None:
            watcher.report.publish(auth.sign(BlockStatus(
                header=Header(stamp=seconds_to_time(watcher.now_s())), robot_name='member_1',
                partition=HAZARD_PARTITION, block=HAZARD_BLOCK,
                status=BlockStatus.STATUS_HAZARDOUS, confidence=1.0, sequence=2 * 10**6)))

        assert wait_for(lambda: list(watcher.team.partition_status) != status_before, 20.0,
                        signed_report), status_before
    finally:
        watcher.destroy_node()
        rclpy.try_shutdown(context=context)
    assert processes.stop(leader) == 0 and processes.stop(member) == 0
    leader_drops, member_drops = _dropped(processes.log(leader)), _dropped(processes.log(member))
    assert "'heartbeat.mac'" in leader_drops and "'block_status.mac'" in leader_drops, (
        leader_drops)
    assert "'assignment.mac'" in member_drops and "'assignment.sequence'" in member_drops, (
        member_drops)
