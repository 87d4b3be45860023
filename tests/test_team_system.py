"""
System tests of the live team: real sim, leader and member processes over DDS.

They check the mechanisms behind the issue's targets on short runs: frames flow and are
classified correctly; heartbeats reach the leader; a SIGKILLed member is put on standby
within the heartbeat timeout plus one heartbeat period (sim time) and its partition is given
to another robot by the leader's policy; a restarted member reloads its Q-table.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
import random
import re
import signal
import subprocess
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from harness import executable, Processes
from hrl_search_core.building import load_building
from hrl_search_core.member import MemberMDP
from hrl_search_core.policy_cache import default_cache_dir, member_values
from hrl_search_core.qtable_io import (
    DELTA_FORMAT_VERSION, load_qtable_delta, read_header, save_qtable_delta)
from hrl_search_msgs.msg import (
    Assignment, BlockStatus, GroundTruth, RobotState, TeamState)
from hrl_search_msgs.srv import InjectFault
from hrl_search_tools.fuzz import fuzz_publishers, RATE_HZ
import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.system

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
REPORTS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
BUILDING = load_building()
HEARTBEAT_TIMEOUT_S = 2.0
HEARTBEAT_PERIOD_S = 0.5
CLOCK_SKEW_S = 0.2  # the probe's /clock may trail the sim's by a tick or two


@pytest.fixture(scope='session')
def cache_dir() -> Path:
    """Solve the member MDP once for the session (a few seconds), as demo.sh does."""
    path = default_cache_dir()  # the session's own folder, see the root conftest.py
    member_values(MemberMDP(BUILDING), cache_dir=path)
    return path


class Probe(Node):
    """A test node on sim time that records what the team publishes."""

    def __init__(self, context: Context) -> None:
        super().__init__('probe', context=context,
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
        self.reports: list[tuple[BlockStatus, GroundTruth | None]] = []
        self.truth: GroundTruth | None = None
        self.team: TeamState | None = None
        self.orders: list[Assignment] = []
        self.create_subscription(GroundTruth, '/sim/ground_truth', self._on_truth, LATCHED)
        self.create_subscription(TeamState, '/leader/team_state', self._on_team, LATCHED)
        for name in BUILDING.robot_names:
            self.create_subscription(BlockStatus, f'/{name}/block_status', self._on_report,
                                     REPORTS)
            self.create_subscription(Assignment, f'/{name}/assignment', self.orders.append,
                                     LATCHED)

    def _on_truth(self, message: GroundTruth) -> None:
        self.truth = message

    def _on_team(self, message: TeamState) -> None:
        self.team = message

    def _on_report(self, message: BlockStatus) -> None:
        self.reports.append((message, self.truth))

    def sim_time_s(self) -> float:
        """Return the probe's sim time [s]."""
        return self.get_clock().now().nanoseconds * 1e-9

    def working(self) -> set[str]:
        """Return the robots the leader's last team state calls working."""
        if self.team is None:
            return set()
        return {r.robot_name for r in self.team.robots if r.state == RobotState.STATE_WORKING}


def last_order(node: Probe, robot: str) -> Assignment | None:
    """Return the last order the probe heard for ``robot``, if any."""
    return next((o for o in reversed(node.orders) if o.robot_name == robot), None)


@pytest.fixture
def probe(ros_domain: int) -> Iterator[tuple[Probe, Callable[[Callable[[], bool], float], bool]]]:
    """Yield a probe and ``wait_for(condition, timeout_s)`` spinning it until true."""
    context = Context()
    rclpy.init(context=context)
    node = Probe(context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def wait_for(condition: Callable[[], bool], timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            if condition():
                return True
        return condition()

    try:
        yield node, wait_for
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def start_team(processes: Processes, cache: Path, qtables: Path,
               members: list[str]) -> dict[str, subprocess.Popen[bytes]]:
    """Start the sim, the leader and the named members."""
    started = {
        'sim': processes.start('sim', [
            executable('hrl_search_sim', 'sim'), '--ros-args', '-p', 'seed:=3']),
        'leader': processes.start('leader', [
            executable('leader_node', 'leader'), '--ros-args', '-p', 'use_sim_time:=true'])}
    for name in members:
        started[name] = start_member(processes, name, cache, qtables)
    return started


def start_member(processes: Processes, name: str, cache: Path, qtables: Path,
                 log: str | None = None) -> subprocess.Popen[bytes]:
    """Start one member in its namespace."""
    return processes.start(log or name, [
        executable('member_node', 'member'), '--ros-args', '-r', f'__ns:=/{name}',
        '-p', 'use_sim_time:=true', '-p', f'cache_dir:={cache}', '-p', f'qtable_dir:={qtables}'])


def truth_status(truth: GroundTruth, partition: int, block: int) -> int:
    """Return the true status of a block in a GroundTruth message."""
    for p, b, status in zip(truth.block_partition, truth.block_number, truth.block_status):
        if (p, b) == (partition, block):
            return int(status)
    raise KeyError((partition, block))


def test_frames_are_classified_and_heartbeats_reach_the_leader(
        processes: Processes, probe: tuple[Probe, Callable[..., bool]], cache_dir: Path,
        tmp_path: Path) -> None:
    node, wait_for = probe
    started = start_team(processes, cache_dir, tmp_path, ['member_1'])
    assert wait_for(lambda: 'member_1' in node.working(), 90.0), processes.log(started['leader'])
    # Scored: reports that came after the probe's first ground truth (latched, which can
    # reach the probe after the member's first frames).
    assert wait_for(lambda: sum(t is not None for _, t in node.reports) >= 5, 60.0), \
        processes.log(started['member_1'])
    scored = [(r, t) for r, t in node.reports if t is not None]
    correct = sum(r.status == truth_status(t, r.partition, r.block) for r, t in scored)
    assert len(scored) >= 5 and correct >= len(scored) - 1, [
        (r.partition, r.block, r.status) for r, _ in scored]
    robot = next(r for r in node.team.robots if r.robot_name == 'member_1')
    assert robot.last_heard.sec > 0 or robot.last_heard.nanosec > 0


def test_a_killed_member_is_put_on_standby_in_time_and_replaced(
        processes: Processes, probe: tuple[Probe, Callable[..., bool]], cache_dir: Path,
        tmp_path: Path) -> None:
    node, wait_for = probe
    # A move takes 8 s of sim time, so member_3 cannot reach its partition's survivor (two
    # moves away) before it is killed: the leader must give partition 2 to another robot.
    started = start_team(processes, cache_dir, tmp_path, BUILDING.robot_names)
    assert wait_for(lambda: node.working() == set(BUILDING.robot_names), 120.0), (
        processes.log(started['leader']))
    team_stamp = node.team.header.stamp.sec + node.team.header.stamp.nanosec * 1e-9
    assert wait_for(lambda: node.sim_time_s() >= team_stamp, 10.0)  # the probe's clock runs
    killed_at = node.sim_time_s()
    started['member_3'].send_signal(signal.SIGKILL)

    def standby() -> Assignment | None:
        return next((o for o in node.orders if o.robot_name == 'member_3'
                     and o.mode == Assignment.MODE_STANDBY), None)

    assert wait_for(lambda: standby() is not None, 30.0), processes.log(started['leader'])
    order = standby()
    flagged_at = order.header.stamp.sec + order.header.stamp.nanosec * 1e-9
    assert order.reason == Assignment.REASON_HEARTBEAT_LOST
    assert 0.0 < flagged_at - killed_at <= HEARTBEAT_TIMEOUT_S + HEARTBEAT_PERIOD_S + CLOCK_SKEW_S
    # Partition 2 (goal 1's likely partition) has a working searcher again: the leader's
    # policy sends one (the goal-cover term of leader_extension), no rule does.
    assert wait_for(lambda: node.team is not None and any(
        r.partition == 2 and r.state == RobotState.STATE_WORKING and r.robot_name != 'member_3'
        for r in node.team.robots), 10.0), processes.log(started['leader'])


def test_a_restarted_member_reloads_its_qtable(
        processes: Processes, cache_dir: Path, tmp_path: Path) -> None:
    first = start_member(processes, 'member_1', cache_dir, tmp_path, 'first')
    table = tmp_path / 'member_1.npz'
    deadline = time.monotonic() + 90.0
    while 'ready in block' not in processes.log(first) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert processes.stop(first, timeout_s=60.0) == 0, processes.log(first)
    header = read_header(table)
    assert header['format'] == DELTA_FORMAT_VERSION and table.stat().st_size < 1_000_000
    sizes = header['sizes']
    saved = load_qtable_delta(table, 'member', header['base'], sizes)
    # Mark a state no mission reaches; the restarted member must carry it through.
    rows = dict(zip(saved.rows.tolist(), saved.q_rows))
    rows[0] = np.full(sizes['n_actions'], 12345.0)
    save_qtable_delta(table, np.array(list(rows)), np.array(list(rows.values())), 'member',
                      header['base'], sizes, saved.params)

    second = start_member(processes, 'member_1', cache_dir, tmp_path, 'second')
    deadline = time.monotonic() + 90.0
    while 'ready in block' not in processes.log(second) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert f'reloaded Q-table {table}' in processes.log(second)
    assert processes.stop(second, timeout_s=60.0) == 0, processes.log(second)
    reloaded = load_qtable_delta(table, 'member', header['base'], sizes)
    assert 0 in reloaded.rows and reloaded.q_rows[list(reloaded.rows).index(0), 0] == 12345.0


def test_injected_faults_reach_the_leader_as_standby_orders(
        processes: Processes, probe: tuple[Probe, Callable[..., bool]], cache_dir: Path,
        tmp_path: Path) -> None:
    node, wait_for = probe
    started = start_team(processes, cache_dir, tmp_path, ['member_1', 'member_3'])
    assert wait_for(lambda: node.working() >= {'member_1', 'member_3'}, 120.0), (
        processes.log(started['leader']))
    client = node.create_client(InjectFault, '/sim/inject_fault')
    assert client.wait_for_service(timeout_sec=30.0)
    for robot, fault in (('member_1', InjectFault.Request.FAULT_SENSOR),
                         ('member_3', InjectFault.Request.FAULT_DRAIN_BATTERY),
                         ('nobody', InjectFault.Request.FAULT_DESTROY)):
        future = client.call_async(InjectFault.Request(robot_name=robot, fault=fault))
        assert wait_for(future.done, 30.0)
        assert future.result().success == (robot != 'nobody'), future.result().message

    def reason_of(robot: str) -> int | None:
        return next((o.reason for o in node.orders if o.robot_name == robot
                     and o.mode == Assignment.MODE_STANDBY), None)

    assert wait_for(lambda: None not in (reason_of('member_1'), reason_of('member_3')),
                    60.0), processes.log(started['leader'])
    assert reason_of('member_1') == Assignment.REASON_FAULT
    assert reason_of('member_3') == Assignment.REASON_LOW_FUEL


def test_a_restarted_leader_adopts_the_team_and_fails_no_live_member(
        processes: Processes, probe: tuple[Probe, Callable[..., bool]], cache_dir: Path,
        tmp_path: Path) -> None:
    node, wait_for = probe
    started = start_team(processes, cache_dir, tmp_path, BUILDING.robot_names)
    assert wait_for(lambda: node.working() == set(BUILDING.robot_names), 120.0), (
        processes.log(started['leader']))
    assert wait_for(lambda: False, 3.0) is False  # let the first orders settle
    before = {r.robot_name: r.partition for r in node.team.robots}
    started['leader'].send_signal(signal.SIGKILL)
    started['leader'].wait()
    killed_at = node.sim_time_s()
    assert wait_for(lambda: node.sim_time_s() > killed_at + 4.0, 30.0)  # members carry on
    seen = len(node.orders)
    node.team = None
    leader = processes.start('leader-restarted', [
        executable('leader_node', 'leader'), '--ros-args', '-p', 'use_sim_time:=true'])
    assert wait_for(lambda: node.working() == set(BUILDING.robot_names), 60.0), (
        processes.log(leader))
    restarted_at = node.sim_time_s()
    assert {r.robot_name: r.partition for r in node.team.robots} == before
    # No order undoes the team's work while the leader rebuilds (a few heartbeat periods).
    assert wait_for(lambda: node.sim_time_s() > restarted_at + 3 * HEARTBEAT_TIMEOUT_S, 30.0)
    log = processes.log(leader)
    assert 'no heartbeat' not in log and log.count('adopted partition') == 3, log
    after = node.orders[seen:]
    assert not [o for o in after if o.reason in (
        Assignment.REASON_INITIAL, Assignment.REASON_HEARTBEAT_LOST)], after


FUZZ_S = 20.0


def test_malformed_messages_on_every_topic_kill_no_node(
        processes: Processes, probe: tuple[Probe, Callable[..., bool]], cache_dir: Path,
        tmp_path: Path) -> None:
    node, wait_for = probe
    started = start_team(processes, cache_dir, tmp_path, BUILDING.robot_names)
    assert wait_for(lambda: node.working() == set(BUILDING.robot_names), 120.0), (
        processes.log(started['leader']))
    context = Context()
    rclpy.init(context=context)
    fuzzer = rclpy.create_node('fuzzer', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(fuzzer)
    rng = random.Random(12)
    makers: list[tuple[Any, Callable[[], Any], float]] = []  # (publisher, make, weight)
    for robot in BUILDING.robot_names:
        makers += fuzz_publishers(fuzzer, robot, rng)
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and not all(
            p.get_subscription_count() for p, _, _ in makers):
        executor.spin_once(timeout_sec=0.05)
    sent = 0
    weights = [w for _, _, w in makers]
    end = time.monotonic() + FUZZ_S
    try:
        while time.monotonic() < end:
            publisher, make, _ = rng.choices(makers, weights)[0]
            publisher.publish(make())
            sent += 1
            executor.spin_once(timeout_sec=0.0)
            wait_for(lambda: False, 1.0 / RATE_HZ)
    finally:
        fuzzer.destroy_node()
        rclpy.try_shutdown(context=context)
    assert sent >= FUZZ_S * RATE_HZ / 4
    for name, process in started.items():
        assert process.poll() is None, f'{name} died:\n{processes.log(process)}'
    # The team still works: every robot the sim has not destroyed is working.
    assert wait_for(lambda: node.truth is not None and node.team is not None, 10.0)
    truth = node.truth
    assert truth is not None
    alive = {n for n, a in zip(truth.robot_names, truth.robot_alive) if a}
    # Alive robots are heard after the fuzz: none is left failed for silence. (A policy
    # standby is the policy's choice: the fuzz's well-formed reports are taken as news.)
    assert wait_for(lambda: all(
        (order := last_order(node, robot)) is None
        or order.reason != Assignment.REASON_HEARTBEAT_LOST for robot in alive), 10.0), (
        processes.log(started['leader']))
    dropped = {}
    for name, process in started.items():
        assert processes.stop(process, timeout_s=60.0) == 0, processes.log(process)
        log = processes.log(process)
        assert 'Traceback' not in log, log
        found = re.search(r'dropped (\d+) malformed messages', log)
        assert found, f'{name} counted no drops:\n{log}'
        dropped[name] = int(found.group(1))
    assert sum(dropped.values()) >= sent / 4, (sent, dropped)


def test_two_teams_in_their_own_namespaces_do_not_see_each_other(
        processes: Processes, cache_dir: Path, tmp_path: Path) -> None:
    def team(ns: str, members: list[str]) -> dict[str, subprocess.Popen[bytes]]:
        clock = ['-r', f'/clock:={ns}/clock', '-p', 'use_sim_time:=true']
        started = {
            'sim': processes.start(f'{ns[1:]}-sim', [
                executable('hrl_search_sim', 'sim'), '--ros-args', '-r', f'__ns:={ns}',
                '-p', 'destroy_probability:=0.0']),
            'leader': processes.start(f'{ns[1:]}-leader', [
                executable('leader_node', 'leader'), '--ros-args', '-r', f'__ns:={ns}',
                *clock])}
        for name in members:
            started[name] = processes.start(f'{ns[1:]}-{name}', [
                executable('member_node', 'member'), '--ros-args',
                '-r', f'__ns:={ns}/{name}', *clock, '-p', f'cache_dir:={cache_dir}',
                '-p', f'qtable_dir:={tmp_path / ns[1:]}'])
        return started

    team_a = team('/team_a', ['member_1'])
    team_b = team('/team_b', [])
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('watcher', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    states: dict[str, TeamState] = {}
    for ns in ('/team_a', '/team_b'):
        node.create_subscription(TeamState, f'{ns}/leader/team_state',
                                 lambda m, ns=ns: states.__setitem__(ns, m), LATCHED)

    def robot_state(ns: str, name: str) -> int | None:
        state = states.get(ns)
        return next((r.state for r in state.robots if r.robot_name == name), None) if (
            state is not None) else None

    try:
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline and robot_state(
                '/team_a', 'member_1') != RobotState.STATE_WORKING:
            executor.spin_once(timeout_sec=0.1)
        assert robot_state('/team_a', 'member_1') == RobotState.STATE_WORKING, (
            processes.log(team_a['leader']), processes.log(team_a['member_1']))
        end = time.monotonic() + 5.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.1)
        # team_b's leader runs on its own clock and has never heard team_a's member_1.
        assert robot_state('/team_b', 'member_1') == RobotState.STATE_UNKNOWN, (
            processes.log(team_b['leader']))
        assert node.count_publishers('/clock') == 0
        assert node.count_publishers('/team_a/clock') == 1
        assert node.count_subscribers('/team_a/member_1/heartbeat') == 1  # team_a's leader
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def test_diagnostics_and_markers_show_the_mission(
        processes: Processes, probe: tuple[Probe, Callable[..., bool]], cache_dir: Path,
        tmp_path: Path) -> None:
    node, wait_for = probe
    statuses: dict[str, DiagnosticStatus] = {}
    markers: list[MarkerArray] = []

    def on_diagnostics(message: DiagnosticArray) -> None:
        for status in message.status:
            statuses[status.name.split(':')[0]] = status

    node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
    node.create_subscription(MarkerArray, '/leader/markers', markers.append, LATCHED)
    started = start_team(processes, cache_dir, tmp_path, ['member_1'])

    def values(name: str) -> dict[str, str]:
        return {kv.key: kv.value for kv in statuses[name].values} if name in statuses else {}

    def seen() -> bool:
        leader, member, sim = values('/leader'), values('/member_1/member'), values('/sim')
        return (leader.get('heartbeat age member_1', 'never heard').endswith(' s')
                and float(member.get('frames received /s', '0')) > 0.0
                and float(sim.get('frames sent /s', '0')) > 0.0 and len(node.reports) >= 3
                # The statuses are a second apart: wait for ones that count the frames.
                and int(member.get('frames received', '0')) >= 3
                and int(sim.get('frames sent', '0')) >= 3)

    assert wait_for(seen, 120.0), (statuses, processes.log(started['member_1']))
    leader, member, sim = values('/leader'), values('/member_1/member'), values('/sim')
    age = float(leader['heartbeat age member_1'].split()[0])
    assert 0.0 <= age <= HEARTBEAT_TIMEOUT_S, leader
    assert leader['heartbeat age member_2'] == 'never heard'  # not started
    assert statuses['/leader'].level == DiagnosticStatus.WARN  # member_2, member_3 silent
    for keys in (leader, member, sim):
        assert keys['dropped messages'].isdigit(), keys  # a count (a late stamp is dropped)
    assert member['qtable save'] == 'ok' and member['qtable file'].endswith('member_1.npz')
    assert int(member['frames received']) >= 3 and int(sim['frames sent']) >= 3

    # The markers follow the leader's picture: every block, a reported one coloured.
    reported = {(r.partition, r.block) for r, _ in node.reports}
    assert wait_for(lambda: bool(markers), 10.0)
    latest = markers[-1].markers
    blocks = {m.text: m for m in latest if m.ns == 'blocks'}
    assert len(blocks) == len(BUILDING.blocks)
    assert {m.header.frame_id for m in latest} == {'map'}
    coloured = [name for name, m in blocks.items()
                if abs(m.color.r - m.color.g) > 0.1]  # green or red, not grey
    assert any(f'{p}.{b}' in coloured for p, b in reported), (reported, coloured)
    robots = [m for m in latest if m.ns == 'robots']
    assert len(robots) == len(BUILDING.robots) and all(m.type == Marker.SPHERE for m in robots)
    texts = [m.text for m in latest if m.ns == 'assignments']
    assert any(t.startswith('member_1: partition ') for t in texts), texts
