"""
The leader under load: many fake members, a failure detector that must stay inside its bound.

    scripts/bench.sh leader-load [--members 50] [--duration S] [--stop K]

Starts the real leader node (its installed executable, a process of its own) with its
policy switched off (``policy:=none``: the exact leader MDP cannot be built for 50
robots; the heartbeat bookkeeping, the rules' orders and the team state still run) on a
building this tool writes with ``--members`` robots, and beside it, in this process, a
clock publisher (``/clock``, one tick every ``TICK_S`` of wall time at
``--real-time-factor``, as the sim does) and the fake members: every member beats every
``heartbeat_period`` of sim time (phases spread over the period, as independent members
would be), obeys its orders in its heartbeats, and a few members send a block report per
period. ``--stop`` members fall silent at known sim times (spread over the middle of the
run); the tool records the leader's standby orders.

Prints one JSON object: ``members``, ``stopped``, ``detected``,
``detection_latency_max_s`` (sim seconds from the fault, the moment a member's heartbeats
stop, to the standby order's stamp), ``bound_s`` (timeout + one period),
``silence_to_standby_max_s`` (from the stamp of a stopped member's last heartbeat: the
worst case of a fault just after a beat; the bound plus the heartbeat's transport, as the
leader times silence from a heartbeat's arrival), ``false_standbys`` (standby orders
for members that were still beating), ``leader_cpu_fraction`` (the leader process's user
+ system CPU time over the measured wall time, from ``/proc/<pid>/stat``, a fraction of
one core), ``foreign_traffic`` (another process published ``/clock``, the team state or a
member's heartbeats on the same ROS_DOMAIN_ID during the run: the figures are then not
this leader's alone; run again on a free domain), and the settings. Exit 1 unless every
stopped member was detected inside the bound with no false standby and no foreign traffic.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from functools import partial
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

from ament_index_python.packages import get_package_prefix
from builtin_interfaces.msg import Time
from hrl_search_core.building import BlockId, Building, load_building
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, TeamState
import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header
import yaml

TICK_S = 0.02
"""Wall time between two /clock messages, the sim's default tick_period [s]."""
REPORTERS = 5
"""Members that send block reports (one report each per heartbeat period)."""
START_TIMEOUT_S = 60.0
"""Wall time the leader may take to start (imports, building) [s]."""
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
ORDERS = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
REPORTS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Block reports as a member offers them (kept for a leader that joins late)."""
CLOCK = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


def heartbeat_qos(period_s: float) -> QoSProfile:
    """Return the heartbeat QoS a member offers: reliable, volatile, a deadline of the period."""
    return QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE,
                      deadline=Duration(seconds=period_s))


def write_building(members: int, path: Path) -> Building:
    """
    Write the paper building's plan with ``members`` robots to ``path``; return it loaded.

    Robots start spread over the blocks; no fire (the fake members never move), the
    paper file's survivors (the leader's goal count).
    """
    paper = load_building()
    grid_rows: dict[int, dict[int, str]] = {}
    for (p, b), (row, column) in paper.cells.items():
        grid_rows.setdefault(row, {})[column] = f'{p}.{b}'
    width = 1 + max(c for row in grid_rows.values() for c in row)
    grid = '\n'.join(' '.join(row.get(c, '.') for c in range(width))
                     for _, row in sorted(grid_rows.items()))
    blocks = sorted(paper.cells)
    data = {
        'name': f'load-{members}',
        'grid': grid + '\n',
        'doors': [[list(block) for block in sorted(door)] for door in paper.doors],
        'survivors': [list(s) for s in paper.survivors],
        'robots': [{'name': f'member_{i + 1}', 'start': list(blocks[i % len(blocks)])}
                   for i in range(members)],
    }
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return load_building(str(path))


def to_time(seconds: float) -> Time:
    """Return sim seconds as a builtin_interfaces/Time."""
    nanoseconds = int(round(seconds * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def seconds_of(stamp: Time) -> float:
    """Return a builtin_interfaces/Time in seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


@dataclass
class FakeMember:
    """One simulated member: where it is, what it was ordered, when it beats next."""

    name: str
    position: BlockId
    next_beat_s: float
    stop_s: float | None = None
    """Sim time its heartbeats stop; None = beats to the end."""
    sequence: int = 0
    last_beat_s: float | None = None
    assigned_partition: int = 0
    standby: bool = False


class FakeTeam(Node):
    """The clock and the fake members, in one node driven by one wall-time timer."""

    def __init__(self, building: Building, context: Context, period_s: float,
                 real_time_factor: float, stops: dict[str, float]) -> None:
        """Create the publishers and the order subscriptions; the clock starts at once."""
        super().__init__('fake_members', context=context)
        self.period_s = period_s
        self.rtf = real_time_factor
        names = building.robot_names
        self.members = {
            name: FakeMember(name, building.robot(name).start,
                             next_beat_s=1.0 + period_s * i / len(names),
                             stop_s=stops.get(name))
            for i, name in enumerate(names)}
        self.standbys: list[tuple[str, float, int]] = []
        """(robot, order stamp [s, sim], reason) of every standby order."""
        self.team_states = 0
        self.heartbeats_sent = 0
        self.reports_sent = 0
        self.publishers_max: dict[str, int] = {}
        self._clock_pub = self.create_publisher(Clock, '/clock', CLOCK)
        hb_qos = heartbeat_qos(period_s)
        self._beats = {n: self.create_publisher(Heartbeat, f'/{n}/heartbeat', hb_qos)
                       for n in names}
        self._reports = {n: self.create_publisher(BlockStatus, f'/{n}/block_status', REPORTS)
                         for n in names[:REPORTERS]}
        for name in names:
            self.create_subscription(Assignment, f'/{name}/assignment',
                                     partial(self._on_order, name), ORDERS)
        self.create_subscription(TeamState, '/leader/team_state', self._on_team, LATCHED)
        self._wall_start = time.monotonic()
        self.sim_s = 1.0  # a clock at 0 reads as "no clock yet"
        self.create_timer(TICK_S, self._on_tick)

    def count_publishers_of(self, topics: tuple[str, ...]) -> None:
        """Note the most publishers seen per topic: ours and the leader's are one each."""
        for topic in topics:
            self.publishers_max[topic] = max(self.publishers_max.get(topic, 0),
                                             self.count_publishers(topic))

    def _on_order(self, robot: str, message: Assignment) -> None:
        member = self.members[robot]
        member.assigned_partition = message.partition
        member.standby = message.mode == Assignment.MODE_STANDBY
        if member.standby:
            self.standbys.append((robot, seconds_of(message.header.stamp), message.reason))

    def _on_team(self, message: TeamState) -> None:
        self.team_states += 1

    def _on_tick(self) -> None:
        self.sim_s = 1.0 + (time.monotonic() - self._wall_start) * self.rtf
        stamp = to_time(self.sim_s)
        self._clock_pub.publish(Clock(clock=stamp))
        for member in self.members.values():
            if member.next_beat_s > self.sim_s:
                continue
            member.next_beat_s += self.period_s
            if member.stop_s is not None and self.sim_s >= member.stop_s:
                continue
            self._beat(member, stamp)

    def _beat(self, member: FakeMember, stamp: Time) -> None:
        partition, block = member.position
        self._beats[member.name].publish(Heartbeat(
            header=Header(stamp=stamp), robot_name=member.name, sequence=member.sequence,
            health=Heartbeat.HEALTH_OK, energy=1.0, fault=Heartbeat.FAULT_NONE,
            partition=partition, block=block, assigned_partition=member.assigned_partition,
            mode=Heartbeat.MODE_STANDBY if member.standby else Heartbeat.MODE_ACTIVE))
        member.sequence += 1
        member.last_beat_s = self.sim_s
        self.heartbeats_sent += 1
        report = self._reports.get(member.name)
        if report is not None:
            report.publish(BlockStatus(
                header=Header(stamp=stamp), robot_name=member.name, partition=partition,
                block=block, status=BlockStatus.STATUS_FRIENDLY, confidence=1.0,
                survivor_seen=False))
            self.reports_sent += 1


def cpu_seconds(pid: int) -> float:
    """Return a process's user + system CPU time so far [s], from /proc/<pid>/stat."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    # After the command: state is field 3, utime field 14, stime field 15 (proc(5)).
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def stop_times(names: list[str], count: int, duration_s: float, bound_s: float
               ) -> dict[str, float]:
    """
    Choose ``count`` members (spread over the list) and the sim times they fall silent.

    Between a fifth of the run (at least one bound after the start) and the last moment
    that still leaves twice the bound to detect the stop; times count from 1.0 s, where
    the fake clock starts.
    """
    if count == 0:
        return {}
    first = 1.0 + max(duration_s / 5, bound_s)
    last = 1.0 + duration_s - 2 * bound_s
    step = (last - first) / max(count - 1, 1)
    chosen = [names[(i * len(names)) // count] for i in range(count)]
    return {name: round(first + i * step, 2) for i, name in enumerate(chosen)}


def run(options: argparse.Namespace, work: Path) -> dict[str, object]:
    """Run the leader beside the fake team; return the figures."""
    building = write_building(options.members, work / 'building.yaml')
    bound_s = options.heartbeat_timeout + options.heartbeat_period
    stops = stop_times(building.robot_names, options.stop, options.duration, bound_s)
    if options.duration < 5 * bound_s:
        raise SystemExit('leader-load: --duration too short to stop members and detect it; '
                         f'give at least {5 * bound_s:.1f} s')
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    team = FakeTeam(building, context, options.heartbeat_period, options.real_time_factor,
                    stops)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(team)
    leader_exe = Path(get_package_prefix('leader_node')) / 'lib' / 'leader_node' / 'leader'
    command = [str(leader_exe), '--ros-args', '-p', f'building_file:={work / "building.yaml"}',
               '-p', 'use_sim_time:=true', '-p', 'policy:=none',
               '-p', f'heartbeat_timeout:={options.heartbeat_timeout}',
               '-p', f'heartbeat_period:={options.heartbeat_period}',
               '-p', f'cache_dir:={work}']
    with open(work / 'leader.log', 'wb') as log:
        leader = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                  stdin=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + START_TIMEOUT_S
        while team.team_states == 0 and leader.poll() is None:
            if time.monotonic() > deadline:
                raise SystemExit('leader-load: the leader sent no team state in '
                                 f'{START_TIMEOUT_S:.0f} s; see {work / "leader.log"}')
            executor.spin_once(timeout_sec=0.01)
        if leader.poll() is not None:
            raise SystemExit(f'leader-load: the leader exited ({leader.returncode}):\n'
                             + (work / 'leader.log').read_text(errors='replace')[-2000:])
        # The run counts from the leader's first team state: stops and duration shift.
        offset = team.sim_s - 1.0
        for member in team.members.values():
            if member.stop_s is not None:
                member.stop_s += offset
        end_s = team.sim_s + options.duration
        cpu_start, wall_start = cpu_seconds(leader.pid), time.monotonic()
        next_count = wall_start
        while team.sim_s < end_s and leader.poll() is None:
            executor.spin_once(timeout_sec=0.01)
            if time.monotonic() >= next_count:
                team.count_publishers_of(('/clock', '/leader/team_state', '/member_1/heartbeat'))
                next_count += 1.0
        cpu = cpu_seconds(leader.pid) - cpu_start if leader.poll() is None else float('nan')
        wall = time.monotonic() - wall_start
    finally:
        if leader.poll() is None:
            leader.send_signal(2)
            try:
                leader.wait(10.0)
            except subprocess.TimeoutExpired:
                leader.kill()
                leader.wait()
        team.destroy_node()
        rclpy.try_shutdown(context=context)
    stopped = []
    first_standby: dict[str, tuple[float, int]] = {}
    false = 0
    for robot, at_s, reason in team.standbys:
        member = team.members[robot]
        if member.stop_s is None or at_s < member.stop_s:
            false += 1
        else:
            first_standby.setdefault(robot, (at_s, reason))
    for name, member in team.members.items():
        if member.stop_s is None:
            continue
        standby = first_standby.get(name)
        assert member.last_beat_s is not None
        stopped.append({
            'robot': name, 'stopped_s': round(member.stop_s, 2),
            'last_beat_s': round(member.last_beat_s, 2),
            'standby_s': None if standby is None else round(standby[0], 2),
            'reason': None if standby is None else standby[1],
            'latency_s': None if standby is None else round(standby[0] - member.stop_s, 3),
            'silence_s': None if standby is None else round(standby[0] - member.last_beat_s,
                                                            3)})
    latencies = [float(s['latency_s']) for s in stopped  # type: ignore[arg-type]
                 if s['latency_s'] is not None]
    silences = [float(s['silence_s']) for s in stopped  # type: ignore[arg-type]
                if s['silence_s'] is not None]
    return {
        'bench': 'leader-load', 'members': options.members,
        'duration_s': options.duration, 'real_time_factor': options.real_time_factor,
        'heartbeat_period_s': options.heartbeat_period,
        'heartbeat_timeout_s': options.heartbeat_timeout, 'policy': 'none',
        'stopped': len(stopped),
        'detected': sum(s['standby_s'] is not None and s['reason'] ==
                        Assignment.REASON_HEARTBEAT_LOST for s in stopped),
        'detection_latency_max_s': max(latencies) if latencies else None,
        'silence_to_standby_max_s': max(silences) if silences else None,
        'bound_s': bound_s,
        'false_standbys': false,
        'leader_cpu_fraction': round(cpu / wall, 3) if wall > 0 else None,
        'measured_wall_s': round(wall, 1),
        'heartbeats_sent': team.heartbeats_sent, 'block_reports_sent': team.reports_sent,
        'team_states_heard': team.team_states,
        'foreign_traffic': any(n > 1 for n in team.publishers_max.values()),
        'stops': stopped,
    }


def main(args: list[str] | None = None) -> int:
    """Run the load test; print the JSON line; exit 1 if detection missed its bound."""
    parser = argparse.ArgumentParser(
        prog='bench.sh leader-load', description='Run the leader (policy off) with many fake '
        'members; stop a few; report detection latency, false standbys and the CPU.')
    parser.add_argument('--members', type=int, default=50, metavar='N',
                        help='fake members (default 50)')
    parser.add_argument('--duration', type=float, default=60.0, metavar='S',
                        help='sim seconds measured after the leader is up (default 60)')
    parser.add_argument('--stop', type=int, default=3, metavar='K',
                        help='members whose heartbeats stop during the run (default 3)')
    parser.add_argument('--real-time-factor', type=float, default=2.0, metavar='X',
                        help="sim seconds per wall second (default 2, the demo's)")
    parser.add_argument('--heartbeat-period', type=float, default=0.5, metavar='S',
                        help="members' heartbeat period, the leader's check period "
                             "(default 0.5, the nodes' default) [s, sim]")
    parser.add_argument('--heartbeat-timeout', type=float, default=2.0, metavar='S',
                        help="the leader's heartbeat timeout (default 2.0, its default) "
                             '[s, sim]')
    options = parser.parse_args(sys.argv[1:] if args is None else args)
    if options.members < 1 or not 0 <= options.stop <= options.members:
        parser.error('need --members >= 1 and 0 <= --stop <= --members')
    with tempfile.TemporaryDirectory(prefix='leader-load-') as work:
        figures = run(options, Path(work))
    print(json.dumps(figures))
    latency = figures['detection_latency_max_s']
    ok = (not figures['foreign_traffic'] and figures['detected'] == figures['stopped']
          and figures['false_standbys'] == 0
          and (latency is None or latency <= figures['bound_s']))  # type: ignore[operator]
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
