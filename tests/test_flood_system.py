"""
System test: a flood on a robot's heartbeat topic does not push its real heartbeats out.

A real leader with the team key runs on the sim time of a /clock publisher; this test beats
for member_1 (signed, every heartbeat period of sim time) and two other processes flood
``/member_1/heartbeat``, one with forged heartbeats (well-formed, without the key) and one
with malformed ones, ``FLOOD_RATE_HZ`` each. The leader must drop the flood (counted) and
never put member_1 on standby for a lost heartbeat.

A leader stopped (SIGINT) while it reads a flood as fast as two processes can send ends
cleanly, exit code 0 and no traceback, however often: a signal that raised in the middle of
rclpy's take (which the heartbeat subscription calls up to a queue's depth per wake) came out
as "RuntimeError: Unable to convert call argument" (6 of 15 stops, 2026-12-15). Each leader
gets flooders started after it: with one pair of flooders for all ten leaders, one leader in
two CI runs heard nothing of them in 60 s (a new reader behind a writer that outlived the
last one; the suspect is Fast DDS's shared memory, eProsima/Fast-DDS #5053, docs/reliability.md).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
import random
import re
import sys
import time

from harness import executable, Processes, SUPPORT
from hrl_search_msgs.msg import Assignment, Heartbeat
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
HEARTBEAT_PERIOD_S = 0.5
FLOOD_SIM_S = 20.0
"""Sim time under the flood: ten heartbeat timeouts."""
STOPS = 10
"""Leaders stopped under a full-speed flood: before the fix 6 of 15 ended with the traceback,
and one test run of 6 stops in two caught it."""
FLOOD_RATE_HZ = 500
"""Messages a second from each flooding process: 1,000 a second on the topic, 500 times the
member's beat rate in wall time. Before the leader read its heartbeat queue dry at each wake
and before its drop counter stopped asking rclpy's logger for its caller's source line, this
rate put member_1 on standby 2 or 3 times in 20 s (two runs); see docs/reliability.md for
faster floods."""


def stamp_s(message: Assignment) -> float:
    return message.header.stamp.sec + message.header.stamp.nanosec * 1e-9


class Member(Node):
    """Beat for member_1, signed, on sim time; record the leader's orders to it."""

    def __init__(self, context: Context, auth: TeamAuth) -> None:
        super().__init__('fake_member_1', context=context,
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
        self._auth = auth
        self.sequence = 0
        self.sent_s: list[float] = []
        self.orders: list[Assignment] = []
        self._publisher = self.create_publisher(Heartbeat, '/member_1/heartbeat', 10)
        self.create_subscription(Assignment, '/member_1/assignment', self.orders.append,
                                 LATCHED)
        self.create_timer(HEARTBEAT_PERIOD_S, self._beat)

    def now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _beat(self) -> None:
        if self.now_s() <= 0.0:
            return
        self._publisher.publish(self._auth.sign(Heartbeat(
            header=Header(stamp=seconds_to_time(self.now_s())), robot_name='member_1',
            sequence=self.sequence, health=Heartbeat.HEALTH_OK, energy=0.9)))
        self.sequence += 1
        self.sent_s.append(self.now_s())

    def lost(self) -> list[Assignment]:
        return [o for o in self.orders if o.mode == Assignment.MODE_STANDBY
                and o.reason == Assignment.REASON_HEARTBEAT_LOST]


def test_a_heartbeat_flood_does_not_push_the_real_heartbeats_out(
        processes: Processes, tmp_path: Path) -> None:
    key_file = tmp_path / 'team.key'
    make_key_file(key_file)
    processes.start('clock', [sys.executable, str(SUPPORT / 'clock.py'), '2.0'])
    leader = processes.start('leader', [
        executable('leader_node', 'leader'), '--ros-args', '-p', 'use_sim_time:=true',
        '-p', f'team_key_file:={key_file}'])
    context = Context()
    rclpy.init(context=context)
    member = Member(context, TeamAuth(read_key_file(key_file)))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(member)

    def wait_for(condition: Callable[[], bool], timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not condition():
            executor.spin_once(timeout_sec=0.05)
        return condition()

    floods = []
    try:
        assert wait_for(lambda: any(o.mode == Assignment.MODE_ACTIVE for o in member.orders),
                        120.0), processes.log(leader)
        floods = [processes.start(f'flood_{kind}', [
            sys.executable, str(SUPPORT / 'flood.py'), '/member_1/heartbeat', 'member_1', kind,
            str(FLOOD_RATE_HZ)])
            for kind in ('forged', 'malformed')]
        assert wait_for(lambda: all('sent' in processes.log(f) for f in floods), 30.0)
        start = member.now_s()
        wait_for(lambda: member.now_s() > start + FLOOD_SIM_S, 120.0)
        lost = [(stamp_s(o), o.detail) for o in member.lost() if stamp_s(o) > start]
    finally:
        member.destroy_node()
        rclpy.try_shutdown(context=context)
    sent = [int(re.findall(r'sent (\d+)', processes.log(f))[-1]) for f in floods]
    for flood in floods:
        processes.stop(flood)
    assert processes.stop(leader) == 0
    drops = next(line for line in processes.log(leader).splitlines()
                 if 'malformed messages:' in line)
    dropped = int(re.search(r'dropped (\d+) malformed', drops).group(1))
    print(f'flood: sent {sent} in {FLOOD_SIM_S} s of sim time from {start:.1f} s, leader '
          f'dropped {dropped}, standby orders {lost}')
    gaps = [b - a for a, b in zip(member.sent_s, member.sent_s[1:]) if a > start]
    assert not lost, (lost, sent, drops, max(gaps))
    assert dropped >= sum(sent) / 10, (sent, drops)


def test_a_leader_stopped_under_a_flood_ends_cleanly(
        processes: Processes, tmp_path: Path) -> None:
    processes.start('clock', [sys.executable, str(SUPPORT / 'clock.py'), '2.0'])
    rng = random.Random(3)
    for stop in range(STOPS):
        leader = processes.start(f'leader_{stop}', [
            executable('leader_node', 'leader'), '--ros-args', '-p', 'use_sim_time:=true'])
        # Flooders of their own for each leader: a writer that outlives a stopped reader may
        # never deliver to the next one over shared memory (see the module's docstring).
        floods = [processes.start(f'flood_{kind}_{stop}', [
            sys.executable, str(SUPPORT / 'flood.py'), '/member_1/heartbeat', 'member_1', kind,
            '0']) for kind in ('forged', 'malformed')]
        deadline = time.monotonic() + 60.0
        while 'dropped a malformed heartbeat' not in processes.log(leader):
            assert time.monotonic() < deadline and leader.poll() is None, (
                processes.log(leader), [processes.log(f) for f in floods])
            time.sleep(0.1)
        time.sleep(rng.uniform(0.5, 2.0))  # anywhere in the flood
        code = processes.stop(leader)
        log = processes.log(leader)
        assert code == 0 and 'Traceback' not in log, (stop, code, log[-3000:])
        for flood in floods:
            assert flood.poll() is None, processes.log(flood)
            processes.stop(flood)
