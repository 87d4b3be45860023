"""
The fault benchmark: every fault kind against a live team, several times; false alarms; fuzz.

    scripts/bench.sh faults [--runs N] [--kinds K ...] [--fault-free N] [--building FILE]

Each run starts the demo's processes (sim, leader, one member per robot, as
:mod:`hrl_search_tools.mission_run` does) on a DDS domain of its own with fresh Q-table
files, waits until every robot works, injects one fault at a known sim time and watches
with a probe node (orders, team state, heartbeats, ``/clock``, ground truth) until the
mission ends or the run's wall-time limit. Even-numbered runs of a kind (the first
included) put the whole team in a namespace (``/faults``, ``/clock`` remapped), the others
run it in the root namespace as the demo does.

Faults (what ``scripts/inject_fault.sh`` does, done here directly so the fault's sim time
is known): ``kill`` (SIGKILL the member), ``freeze`` (SIGSTOP, never resumed),
``thaw`` (SIGSTOP, then SIGCONT ``THAW_AFTER_S`` later), ``drain``, ``sensor``,
``destroy`` (the sim's ``inject_fault`` service), ``leader-kill`` (SIGKILL the leader and
start a new one ``LEADER_RESTART_AFTER_S`` later), ``cut-link`` (the robot's link down,
never up again) and ``restore-link`` (down, then up ``THAW_AFTER_S`` later). The cut-link
kinds run in a child bench in the leader's network namespace, with each member in one of
its own (:mod:`hrl_search_tools.netns`, made and removed here; they need root and ``ip``,
else ``unavailable_kinds`` says why).

Per kind: ``detected`` (a standby order for the robot, or for ``leader-kill`` the new
leader's team state lists every live robot working), ``latency_*_s`` (sim seconds from the
fault to that standby; for ``leader-kill`` from the restart to the rebuilt team state),
``from_first_frame_*_s`` (sensor: from the robot's first camera frame after the fault),
``reassigned`` (another robot working in the robot's partition after the standby, out of
``reassign_checked`` runs where goals were still open), ``recovered`` (thaw, restore-link:
the robot is heard again after the resume and given work, an active order or working in a
later team state; leader-kill: rebuilt with no heartbeat-lost or initial order from the new
leader), ``missions_completed`` (all
survivors found within the run), ``qtables_intact`` (runs where every member's Q-table
file loads and verifies with :mod:`hrl_search_core.qtable_io`).

Over all runs and ``--fault-free`` missions run beside one busy process per core:
``false_standbys`` (heartbeat-lost standby orders for robots that were alive and neither
killed nor frozen), ``heartbeat_gap_p99_s`` (sim time between two beats of a robot not
silenced), ``nodes_died`` (processes that ended before they were stopped, other than the
ones killed on purpose). A fuzz phase (``--fuzz-s``) publishes the malformed messages of
:mod:`hrl_search_tools.fuzz` on every topic while a team runs: ``bad_inputs_sent`` and
``bad_inputs_dropped`` (the nodes' own counts, from their logs at shutdown). An intruder
phase (``--intruder-s``, :mod:`hrl_search_tools.intruder`) sends forged and replayed
heartbeats, block reports and orders without the key beside another team:
``intruder_sent``, ``intruder_accepted`` (what the team acted on) and
``intruder_accepted_by`` (that count by clause of :meth:`Intruder.accepted`; the evidence
is in ``intruder/accepted.txt`` of ``--out``).

This module is over 400 lines: it is one benchmark, whose phases share the team, the probe
and the figures; the intruder's messages and the namespaces are modules of their own.

Progress goes to stderr; the last line of stdout is one JSON object.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from functools import partial
import importlib.util
import json
import math
import os
from pathlib import Path
import random
import re
import secrets
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

from hrl_search_core.building import Building, default_building_path
from hrl_search_core.policy_cache import default_cache_dir
from hrl_search_core.qtable_io import load_qtable, load_qtable_delta, QTableError, read_header
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, RobotState, TeamState
from hrl_search_msgs.srv import InjectFault
from hrl_search_ros.auth import read_key_file, TeamAuth
from hrl_search_tools.fuzz import fuzz_publishers, RATE_HZ
from hrl_search_tools.intruder import DETAIL, Intruder, log_time
from hrl_search_tools.mission import Interrupts
from hrl_search_tools.mission_run import (
    LATCHED, MissionObserver, parse_args as mission_parse_args, prepare_policies, stop_all,
    team_key, team_processes, TeamProcess)
from hrl_search_tools.netns import (
    bridged_namespaces, in_namespace, set_link, space_name, unavailable)
from hrl_search_tools.options import building_option
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import Image

NETNS_KINDS = ['cut-link', 'restore-link']
"""Faults run with the leader (and the sim and the probe) and each member in a network
namespace of its own (:mod:`hrl_search_tools.netns`), in a child bench process."""
KINDS = ['kill', 'freeze', 'thaw', 'drain', 'sensor', 'destroy', 'leader-kill', *NETNS_KINDS]
SERVICE_FAULTS = {'drain': InjectFault.Request.FAULT_DRAIN_BATTERY,
                  'sensor': InjectFault.Request.FAULT_SENSOR,
                  'destroy': InjectFault.Request.FAULT_DESTROY}
SILENCING = {'kill', 'freeze', 'thaw', 'destroy', *NETNS_KINDS}
"""Faults after which the robot's heartbeat-lost standby is right (destroy: it may beat on)."""
RESUMING = {'thaw', 'restore-link'}
"""Faults undone after ``THAW_AFTER_S``: SIGCONT, link up."""
THAW_AFTER_S = 8.0
"""Sim time between SIGSTOP and SIGCONT in a thaw run, link down and up in a restore-link
run [s]."""
RECOVER_WATCH_S = 15.0
"""Sim time watched after the resume for the recovery, also past the mission's end [s]."""
LEADER_RESTART_AFTER_S = 4.0
"""Sim time the team runs without a leader in a leader-kill run [s]."""
SETTLE_S = 3.0
"""Sim time after every robot works before the fault [s]."""
WATCH_S = 30.0
"""Sim time watched after the fault at least, for detection, cover and recovery [s]."""
WATCH_WALL_S = 180.0
"""Wall time a member fault is watched at most: if sim time stops (a node blocked inside
DDS, docs/reliability.md), the run ends as not completed instead of the bench hanging."""
NAMESPACE = '/faults'
BLOCK_HAZARDOUS = BlockStatus.STATUS_HAZARDOUS


@dataclass
class Run:
    """What one run saw."""

    kind: str
    robot: str
    ns: str
    fault_s: float | None = None
    standby_s: float | None = None
    first_frame_s: float | None = None
    """Sensor runs: the stamp of the robot's first camera frame after the fault (none
    comes while it drives, up to a move of 8 s) [s sim]."""
    rebuilt_s: float | None = None
    reassigned: bool | None = None
    recovered: bool | None = None
    completed: bool = False
    qtables_intact: bool = False
    false_standbys: int = 0
    nodes_died: list[str] = field(default_factory=list)
    contradictory_orders: int = 0
    exit_reason: str = ''

    def from_first_frame(self) -> float | None:
        """Return the sim seconds from the first frame after the fault to the standby."""
        if self.first_frame_s is None or self.standby_s is None:
            return None
        return self.standby_s - self.first_frame_s

    def latency(self) -> float | None:
        """Return the detection latency [s sim], if detected."""
        if self.kind == 'leader-kill':
            return self.rebuilt_s
        if self.fault_s is None or self.standby_s is None:
            return None
        return self.standby_s - self.fault_s


class FaultProbe(MissionObserver):
    """The mission observer, plus every order, the team state and the heartbeats."""

    def __init__(self, building: Building, context: Context, ns: str) -> None:
        """Subscribe to the team's topics in namespace ``ns``."""
        super().__init__(building, context, ns)
        self.orders: list[Assignment] = []
        self.team: TeamState | None = None
        self.team_states: list[TeamState] = []
        self.beats: dict[str, list[float]] = {name: [] for name in building.robot_names}
        self.frames: list[float] = []
        """Stamps of the camera frames of the robot :meth:`watch_frames` names."""
        self.create_subscription(TeamState, f'{ns}/leader/team_state', self._on_team, LATCHED)
        for name in building.robot_names:
            self.create_subscription(Heartbeat, f'{ns}/{name}/heartbeat',
                                     partial(self._on_beat, name), 10)

    def _on_order(self, message: Assignment) -> None:
        super()._on_order(message)
        self.orders.append(message)

    def watch_frames(self, robot: str, ns: str) -> None:
        """Record the stamps of ``robot``'s camera frames from now on."""
        self.create_subscription(Image, f'{ns}/{robot}/camera/image_raw',
                                 lambda m: self.frames.append(stamp_s(m)),
                                 qos_profile_sensor_data)

    def _on_beat(self, name: str, message: Heartbeat) -> None:
        self.beats[name].append(stamp_s(message))

    def _on_team(self, message: TeamState) -> None:
        self.team = message
        self.team_states.append(message)

    def robot_state(self, name: str) -> RobotState | None:
        """Return the robot's line of the last team state."""
        if self.team is None:
            return None
        return next((r for r in self.team.robots if r.robot_name == name), None)

    def working(self) -> set[str]:
        """Return the robots the last team state calls working."""
        if self.team is None:
            return set()
        return {r.robot_name for r in self.team.robots if r.state == RobotState.STATE_WORKING}

    def alive(self) -> set[str]:
        """Return the robots living in the ground truth; every robot before any truth."""
        truth = self.log.truth
        if truth is None:
            return set(self.building.robot_names)
        return {name for name in self.building.robot_names if truth.alive.get(name, True)}


def stamp_s(message: Any) -> float:
    """Return a message's header stamp [s]."""
    return message.header.stamp.sec + message.header.stamp.nanosec * 1e-9


def qtables_intact(folder: Path) -> bool:
    """Return True when every Q-table file in ``folder`` loads and verifies."""
    for path in sorted(folder.glob('*.npz')):
        try:
            header = read_header(path)
            if 'base' in header:
                load_qtable_delta(path, 'member', header['base'], header['sizes'])
            else:
                load_qtable(path, 'member')
        except (QTableError, OSError, KeyError, ValueError) as error:
            progress(f'  Q-table {path} does not load: {error}')
            return False
    return True


def progress(line: str) -> None:
    """Write a progress line on stderr."""
    sys.stderr.write(line + '\n')
    sys.stderr.flush()


class Team:
    """One live team on its own domain, with a probe spinning in this process."""

    def __init__(self, building: Building, building_file: str, options: argparse.Namespace,
                 domain: int, ns: str, run_dir: Path, cache_dir: Path,
                 interrupts: Interrupts, spaces: dict[str, str] | None = None) -> None:
        """
        Start the team's processes and the probe.

        :param spaces: robot -> network namespace its member runs in (cut-link runs; the
            sim, the leader and the probe run in this process's namespace).
        """
        self.building = building
        self.spaces = spaces or {}
        self.interrupts = interrupts
        os.environ['ROS_DOMAIN_ID'] = str(domain)  # the processes inherit it
        os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        self.qtables = run_dir / 'qtables'
        mission = mission_parse_args(['--seed', str(options.seed), '--real-time-factor',
                                      str(options.real_time_factor)])
        self.processes = team_processes(building, mission, building_file, cache_dir, run_dir,
                                        ns, self.qtables)
        for process in self.processes:
            if process.name in self.spaces:
                process.command = in_namespace(self.spaces[process.name], process.command)
        self.by_name = {p.name: p for p in self.processes}
        self.context = Context()
        args = ['--ros-args', '-r', f'/clock:={ns}/clock'] if ns else None
        rclpy.init(args=args, context=self.context, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.probe = FaultProbe(building, self.context, ns)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.probe)
        self.ns = ns
        self.expected_exits: set[str] = set()
        for process in self.processes:
            process.start()

    def wait_for(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        """Spin the probe until ``condition`` holds, the wall timeout or an interrupt."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not self.interrupts.count:
            self.executor.spin_once(timeout_sec=0.05)
            if condition():
                return True
        return condition()

    def sim_s(self) -> float:
        """Return the probe's sim time [s]."""
        return self.probe.sim_time_s()

    def died(self) -> list[str]:
        """Return the processes that ended though nobody meant them to."""
        return [p.name for p in self.processes
                if not p.running() and p.name not in self.expected_exits]

    def close(self) -> None:
        """Resume stopped members, stop every process, end the probe."""
        for process in self.processes:
            process.signal(signal.SIGCONT)
        stop_all(self.processes, self.interrupts)
        self.probe.destroy_node()
        rclpy.try_shutdown(context=self.context)


def false_standbys(team: Team, silenced: dict[str, float]) -> int:
    """
    Count heartbeat-lost standby orders for robots that were alive and not silenced.

    :param silenced: robot -> sim time from which we silenced it (killed or frozen).
    """
    count = 0
    alive = team.probe.alive()
    for order in team.probe.orders:
        if order.mode != Assignment.MODE_STANDBY or (
                order.reason != Assignment.REASON_HEARTBEAT_LOST):
            continue
        name = order.robot_name
        if name in alive and stamp_s(order) < silenced.get(name, math.inf):
            count += 1
            progress(f'  false standby: {name} at {stamp_s(order):.2f} s ({order.detail})')
    return count


def beat_gaps(team: Team, silenced: dict[str, float]) -> list[float]:
    """Return the gaps between two beats of a robot, before any silence of it [s sim]."""
    gaps: list[float] = []
    for name, stamps in team.probe.beats.items():
        until = silenced.get(name, math.inf)
        kept = sorted(s for s in stamps if s < until)
        gaps += [b - a for a, b in zip(kept, kept[1:]) if b > a]
    return gaps


def inject(team: Team, kind: str, robot: str, run: Run, silenced: dict[str, float]) -> bool:
    """Inject the fault now; return False if it could not be."""
    probe = team.probe
    run.fault_s = team.sim_s()
    if kind in SERVICE_FAULTS:
        client = probe.create_client(InjectFault, f'{team.ns}/sim/inject_fault')
        if not client.wait_for_service(timeout_sec=20.0):
            return False
        future = client.call_async(InjectFault.Request(robot_name=robot,
                                                       fault=SERVICE_FAULTS[kind]))
        if not team.wait_for(future.done, 20.0) or not future.result().success:
            return False
        if kind == 'destroy':
            silenced[robot] = run.fault_s
        return True
    if kind == 'leader-kill':
        team.by_name['leader'].signal(signal.SIGKILL)
        team.expected_exits.add('leader')
        return True
    if kind in NETNS_KINDS:
        set_link(team.spaces[robot], up=False)
        silenced[robot] = run.fault_s
        return True
    team.by_name[robot].signal(signal.SIGKILL if kind == 'kill' else signal.SIGSTOP)
    if kind == 'kill':
        team.expected_exits.add(robot)
    silenced[robot] = run.fault_s
    return True


def resume(team: Team, kind: str, robot: str) -> None:
    """Undo a thaw's or a restore-link's fault: SIGCONT, link up."""
    if kind == 'thaw':
        team.by_name[robot].signal(signal.SIGCONT)
    else:
        set_link(team.spaces[robot], up=True)


def watch_member_fault(team: Team, run: Run, partition: int) -> None:
    """
    Wait for the standby, the cover of the robot's partition and (thaw, restore) the recovery.

    Recovered: after the resume the robot is heard again and the leader gives it work (an
    active order, or it is working in a team state stamped after the resume). The watch goes
    on past the mission's end for that, up to ``RECOVER_WATCH_S``: the nodes still run.
    """
    probe, robot = team.probe, run.robot

    def standby() -> Assignment | None:
        return next((o for o in probe.orders if o.robot_name == robot
                     and o.mode == Assignment.MODE_STANDBY
                     and stamp_s(o) >= (run.fault_s or 0.0) - 0.1), None)

    assert run.fault_s is not None
    end_s = run.fault_s + WATCH_S
    thawed_s: float | None = None
    wall_end = time.monotonic() + WATCH_WALL_S
    while not team.interrupts.count:
        if time.monotonic() > wall_end:
            print(f'  {run.kind} {robot}: watched {WATCH_WALL_S:.0f} s of wall time, sim '
                  f'time at {team.sim_s():.2f} s (stopped?); the run ends', file=sys.stderr,
                  flush=True)
            break
        team.wait_for(lambda: False, 0.2)
        now = team.sim_s()
        order = standby()
        if order is not None and run.standby_s is None:
            run.standby_s = stamp_s(order)
        if run.kind == 'sensor' and run.first_frame_s is None:
            run.first_frame_s = next((f for f in probe.frames if f >= run.fault_s), None)
        if run.kind in RESUMING and thawed_s is None and now >= run.fault_s + THAW_AFTER_S:
            resume(team, run.kind, robot)
            thawed_s = now
            end_s = max(end_s, thawed_s + RECOVER_WATCH_S)
        team_state = probe.team
        if run.standby_s is not None and run.reassigned is None and team_state is not None \
                and stamp_s(team_state) > run.standby_s and partition > 0 \
                and not all(team_state.goal_achieved) and any(
                    r.partition == partition and r.state == RobotState.STATE_WORKING
                    and r.robot_name != robot for r in team_state.robots):
            run.reassigned = True
        if thawed_s is not None and not run.recovered:
            run.recovered = recovered(probe, robot, thawed_s)
        if now >= end_s or (probe.log.exit_reason() is not None
                            and (run.kind not in RESUMING or run.recovered)):
            break
    if run.reassigned is None and run.standby_s is not None and probe.team is not None \
            and not all(probe.team.goal_achieved):
        run.reassigned = False


def recovered(probe: FaultProbe, robot: str, resumed_s: float) -> bool:
    """Return True when the robot was heard after ``resumed_s`` and given work since."""
    heard = any(s > resumed_s for s in probe.beats[robot])
    given = any(o.robot_name == robot and o.mode == Assignment.MODE_ACTIVE
                and stamp_s(o) >= resumed_s for o in probe.orders)
    state = probe.robot_state(robot)
    working = bool(state is not None and probe.team is not None
                   and stamp_s(probe.team) > resumed_s
                   and state.state == RobotState.STATE_WORKING)
    return heard and (given or working)


def watch_leader_fault(team: Team, run: Run, leader: TeamProcess, run_dir: Path) -> None:
    """Restart the leader after a while; wait until it has rebuilt the team."""
    probe = team.probe
    assert run.fault_s is not None
    team.wait_for(lambda: team.sim_s() >= (run.fault_s or 0.0) + LEADER_RESTART_AFTER_S, 60.0)
    seen = len(probe.orders)
    probe.team = None
    restarted = TeamProcess('leader-restarted', leader.command, run_dir / 'leader-restarted.log')
    restarted.start()
    team.processes.append(restarted)
    restarted_s = team.sim_s()

    def rebuilt() -> bool:
        return bool(probe.team is not None and probe.working() >= probe.alive())

    if team.wait_for(rebuilt, 60.0):
        run.rebuilt_s = team.sim_s() - restarted_s
    team.wait_for(lambda: team.sim_s() >= restarted_s + WATCH_S, 90.0)
    run.contradictory_orders = sum(o.reason in (Assignment.REASON_HEARTBEAT_LOST,
                                                Assignment.REASON_INITIAL)
                                   for o in probe.orders[seen:])
    run.recovered = run.rebuilt_s is not None and run.contradictory_orders == 0


def run_one(kind: str, index: int, options: argparse.Namespace, building: Building,
            building_file: str, cache_dir: Path, out: Path, domain: int,
            interrupts: Interrupts, spaces: dict[str, str] | None = None
            ) -> tuple[Run, list[float]]:
    """
    Run one mission with one fault of ``kind`` (or none: kind 'none').

    :param spaces: robot -> network namespace of its member (cut-link, restore-link).
    """
    robot = building.robot_names[index % len(building.robot_names)]
    ns = NAMESPACE if index % 2 == 0 and kind != 'none' else ''
    run_dir = out / f'{kind}-{index}'
    run_dir.mkdir(parents=True)
    run = Run(kind, robot, ns)
    silenced: dict[str, float] = {}
    for space in (spaces or {}).values():
        set_link(space, up=True)  # a cut-link run before this one left its robot's link down
    team = Team(building, building_file, options, domain, ns, run_dir, cache_dir, interrupts,
                spaces)
    if kind == 'sensor':  # from the start: a best-effort subscription needs discovery
        team.probe.watch_frames(robot, ns)
    start = time.monotonic()
    try:
        everyone = set(building.robot_names)
        if not team.wait_for(lambda: team.probe.working() == everyone, 150.0):
            progress(f'  the team never worked (working: {sorted(team.probe.working())})')
        settle = team.sim_s() + SETTLE_S
        team.wait_for(lambda: team.sim_s() >= settle, 30.0)
        if kind != 'none':
            state = team.probe.robot_state(robot)
            partition = state.partition if state is not None else 0
            if inject(team, kind, robot, run, silenced):
                if kind == 'leader-kill':
                    watch_leader_fault(team, run, team.by_name['leader'], run_dir)
                else:
                    watch_member_fault(team, run, partition)
            else:
                progress(f'  could not inject {kind} into {robot}')
        remaining = options.run_timeout - (time.monotonic() - start)
        team.wait_for(lambda: team.probe.log.exit_reason() is not None, max(0.0, remaining))
        run.exit_reason = team.probe.log.exit_reason() or 'timeout'
        run.completed = run.exit_reason == 'all survivors found'
        run.nodes_died = team.died()
        run.false_standbys = false_standbys(team, silenced)
        gaps = beat_gaps(team, silenced)
    finally:
        team.close()
    run.qtables_intact = qtables_intact(team.qtables)
    return run, gaps


def fuzz_phase(options: argparse.Namespace, building: Building, building_file: str,
               cache_dir: Path, out: Path, domain: int,
               interrupts: Interrupts) -> tuple[int, int, list[str]]:
    """Publish malformed messages on every topic while a team runs; return sent, dropped."""
    run_dir = out / 'fuzz'
    run_dir.mkdir(parents=True)
    team = Team(building, building_file, options, domain, '', run_dir, cache_dir, interrupts)
    sent = 0
    try:
        team.wait_for(lambda: team.probe.working() == set(building.robot_names), 150.0)
        rng = random.Random(12)
        makers = []
        for robot in building.robot_names:
            makers += fuzz_publishers(team.probe, robot, rng, building=building)
        team.wait_for(lambda: all(p.get_subscription_count() for p, _, _ in makers), 10.0)
        weights = [w for _, _, w in makers]
        end = time.monotonic() + options.fuzz_s
        while time.monotonic() < end and not interrupts.count:
            publisher, make, _ = rng.choices(makers, weights)[0]
            publisher.publish(make())
            sent += 1
            team.wait_for(lambda: False, 1.0 / RATE_HZ)
        team.wait_for(lambda: False, 2.0)
        died = team.died()
    finally:
        team.close()
    dropped = 0
    for process in team.processes:
        found = re.search(r'dropped (\d+) malformed messages', process.log_path.read_text())
        dropped += int(found.group(1)) if found else 0
    return sent, dropped, died


INTRUDER_PERIOD_S = 0.1
"""Wall time between two intruder rounds: 10 a second, as tests/test_intruder_system.py (a
flood is not this phase's subject: see the flood test and docs/reliability.md)."""


def intruder_phase(options: argparse.Namespace, building: Building, building_file: str,
                   cache_dir: Path, out: Path, domain: int,
                   interrupts: Interrupts) -> tuple[int, dict[str, int], bool, list[str]]:
    """
    Run an intruder without the key beside a team (:mod:`hrl_search_tools.intruder`).

    :return: messages sent, messages the team acted on (by clause), whether the control
        order signed with the key was taken, processes that died.
    """
    run_dir = out / 'intruder'
    run_dir.mkdir(parents=True)
    team = Team(building, building_file, options, domain, '', run_dir, cache_dir, interrupts)
    probe = team.probe
    try:
        team.wait_for(lambda: probe.working() == set(building.robot_names), 150.0)
        intruder = Intruder(probe, building, '', TeamAuth(read_key_file(team_key())))
        team.wait_for(intruder.ready, 20.0)
        began = time.time()  # the nodes' log lines carry wall time
        seen_orders, states = len(probe.orders), len(probe.team_states)
        end = time.monotonic() + options.intruder_s
        while time.monotonic() < end and not interrupts.count:
            intruder.send_round(team.sim_s(), lie(probe))
            team.wait_for(lambda: False, INTRUDER_PERIOD_S)
        team.wait_for(lambda: False, 2.0)
        # the control: an order signed with the key, with the intruder's detail, is taken
        # and its sequence read (the replay count reads sequences)
        robot = building.robot_names[0]
        control_s = time.time()
        state = probe.robot_state(robot)
        intruder.control(team.sim_s(), robot, state.partition if state else 1)
        team.wait_for(lambda: False, 3.0)
        died = team.died()
    finally:
        team.close()
    # Read after the nodes stopped: a log is complete only then.
    member_logs = {name: log_between(team, name, -math.inf, control_s)
                   for name in building.robot_names}
    control_taken = (DETAIL, intruder.control_sequence) in Intruder.taken(
        log_between(team, robot, control_s, math.inf))
    accepted, why = intruder.accepted(probe.orders[seen_orders:],
                                      probe.team_states[max(0, states - 1):], member_logs, began)
    (run_dir / 'accepted.txt').write_text(''.join(line + '\n' for line in why))
    for line in why:
        progress(f'  intruder acted on: {line}')
    return intruder.sent, accepted, control_taken, died


def log_between(team: Team, name: str, start: float, end: float) -> str:
    """Return a process's log lines stamped in [start, end) [s, wall time since the epoch]."""
    text = team.by_name[name].log_path.read_text(errors='replace')
    return '\n'.join(line for line in text.splitlines()
                     if start <= log_time(line) < end)


def lie(probe: FaultProbe) -> tuple[int, int, int] | None:
    """
    Return a block report contrary to the truth: (partition, block, status), or None.

    Hazardous in a partition without fire, else friendly for a partition's only burning
    block (either would change the partition's status).
    """
    truth = probe.log.truth
    if truth is None:
        return None
    for (partition, block) in sorted(truth.block_status):
        if not burning(probe, partition):
            return partition, block, BLOCK_HAZARDOUS
    for (partition, block), status in sorted(truth.block_status.items()):
        fires = [b for (p, b), s in truth.block_status.items()
                 if p == partition and s == BLOCK_HAZARDOUS]
        if fires == [block]:
            return partition, block, BlockStatus.STATUS_FRIENDLY
    return None


def burning(probe: FaultProbe, partition: int) -> bool:
    """Return True when the last ground truth has fire in ``partition``."""
    truth = probe.log.truth
    return truth is not None and any(
        status == BLOCK_HAZARDOUS for (p, _), status in truth.block_status.items()
        if p == partition)


def netns_runs(options: argparse.Namespace, argv: list[str], kinds: list[str],
               building: Building, out: Path, interrupts: Interrupts
               ) -> tuple[list[Run], list[float], str]:
    """
    Run the cut-link kinds with the leader and each member in its own network namespace.

    The namespaces are made here and removed at the end, whatever happens. A child bench
    runs in the leader's namespace (with the sim and its probe, the sim's host) and starts
    each member in its robot's namespace; it prints its runs and gaps as one JSON line.

    :return: the runs, the heartbeat gaps, and '' or why none could run.
    """
    why = unavailable()
    if why:
        return [], [], why
    tag = secrets.token_hex(3)
    with bridged_namespaces(['leader', *building.robot_names], tag) as spaces:
        command = in_namespace(spaces['leader'], [
            sys.executable, '-m', 'hrl_search_tools.fault_bench', *argv, '--kinds', *kinds,
            '--fault-free', '0', '--fuzz-s', '0', '--intruder-s', '0', '--leader-load-s', '0',
            '--out', str(out / 'netns'), '--netns-child', tag])
        # Discovery by multicast across the bridge (LOCALHOST would stay in each namespace).
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET')
        child = subprocess.Popen(command, stdout=subprocess.PIPE, text=True, env=env)
        seen = interrupts.count
        while child.poll() is None:
            if interrupts.count > seen:
                seen = interrupts.count
                child.send_signal(signal.SIGINT)
            time.sleep(0.1)
        stdout = child.stdout.read() if child.stdout is not None else ''
    try:
        figures = json.loads(stdout.strip().splitlines()[-1])
        return [Run(**r) for r in figures['runs']], figures['gaps'], ''
    except (IndexError, KeyError, TypeError, ValueError):
        return [], [], f'the namespaced bench failed (exit {child.returncode})'


def summarise(runs: list[Run]) -> dict[str, object]:
    """Return one kind's figures."""
    latencies = [x for x in (r.latency() for r in runs) if x is not None]
    seen = [x for x in (r.from_first_frame() for r in runs) if x is not None]
    checked = [r for r in runs if r.reassigned is not None]
    recover = [r for r in runs if r.recovered is not None]
    return {
        'runs': len(runs),
        'namespaced_runs': sum(bool(r.ns) for r in runs),
        'detected': len(latencies),
        'latency_median_s': round(statistics.median(latencies), 3) if latencies else None,
        'latency_max_s': round(max(latencies), 3) if latencies else None,
        **({'from_first_frame_median_s': round(statistics.median(seen), 3),
            'from_first_frame_max_s': round(max(seen), 3)} if seen else {}),
        'reassigned': sum(bool(r.reassigned) for r in checked),
        'reassign_checked': len(checked),
        'recovered': sum(bool(r.recovered) for r in recover) if recover else None,
        'missions_completed': sum(r.completed for r in runs),
        'qtables_intact': sum(r.qtables_intact for r in runs),
        'false_standbys': sum(r.false_standbys for r in runs),
        'contradictory_orders': sum(r.contradictory_orders for r in runs),
    }


def leader_load(options: argparse.Namespace, domain: int) -> tuple[float | None, str]:
    """
    Return the leader's CPU under 50 members (``bench.sh leader-load``), or why there is none.

    :return: (fraction of one core, '') or (None, the reason).
    """
    if options.leader_load_s <= 0:
        return None, 'skipped: --leader-load-s 0'
    if importlib.util.find_spec('hrl_search_tools.leader_load') is None:
        return None, ('not available: needs scripts/bench.sh leader-load '
                      '(hrl_search_tools.leader_load)')
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    result = subprocess.run(
        [sys.executable, '-m', 'hrl_search_tools.leader_load', '--members', '50',
         '--duration', str(options.leader_load_s)], capture_output=True, text=True, env=env)
    try:
        figures = json.loads(result.stdout.strip().splitlines()[-1])
        return figures['leader_cpu_fraction'], ''
    except (IndexError, KeyError, ValueError):
        return None, f'leader-load failed (exit {result.returncode}): {result.stderr[-300:]}'


def busy_processes() -> list[subprocess.Popen[bytes]]:
    """Start one busy loop per core."""
    return [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
            for _ in range(os.cpu_count() or 1)]


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, Building]:
    """Parse the bench's command line; return the options and the building (else exit 2)."""
    parser = argparse.ArgumentParser(
        prog='bench.sh faults', description='Inject every fault kind into a live team, '
        'several times; count false alarms beside busy processes; fuzz the inputs. '
        'Progress on stderr, one JSON line last on stdout.')
    parser.add_argument('--runs', type=int, default=3, metavar='N',
                        help='runs per fault kind (default 3); even ones in a namespace')
    parser.add_argument('--kinds', nargs='+', default=KINDS, metavar='K', choices=KINDS,
                        help=f'fault kinds (default all: {" ".join(KINDS)}; '
                             f'{" and ".join(NETNS_KINDS)} need root and ip)')
    parser.add_argument('--fault-free', type=int, default=10, metavar='N',
                        help='fault-free missions beside one busy process per core '
                             '(default 10)')
    parser.add_argument('--fuzz-s', type=float, default=10.0, metavar='S',
                        help='seconds of malformed messages on every topic (default 10; 0: '
                             'no fuzz phase)')
    parser.add_argument('--intruder-s', type=float, default=10.0, metavar='S',
                        help='seconds of forged and replayed team messages from a process '
                             'without the key (default 10; 0: no intruder phase)')
    parser.add_argument('--leader-load-s', type=float, default=30.0, metavar='S',
                        help='wall seconds of bench.sh leader-load (50 fake members) for '
                             'leader_cpu_50_members (default 30; 0: skip)')
    parser.add_argument('--building', default='', metavar='FILE',
                        help='building YAML (default: the embedded paper building)')
    parser.add_argument('--seed', type=int, default=0, metavar='N', help='world seed')
    parser.add_argument('--real-time-factor', type=float, default=2.0, metavar='X',
                        help='sim seconds per wall second (default 2)')
    parser.add_argument('--run-timeout', type=float, default=150.0, metavar='S',
                        help='wall seconds a run may take (default 150): a mission not '
                             'ended then counts as not completed')
    parser.add_argument('--domains', type=int, nargs='+', metavar='ID',
                        default=[int(os.environ.get('ROS_DOMAIN_ID', '0') or 0)],
                        help='ROS_DOMAIN_IDs, one per run in turn (default: $ROS_DOMAIN_ID)')
    parser.add_argument('--out', default='', metavar='DIR',
                        help='node logs and Q-tables (default: a temporary folder, removed)')
    parser.add_argument('--cache-dir', default='', metavar='DIR',
                        help='policy cache (default: $XDG_CACHE_HOME/hrl_search)')
    parser.add_argument('--netns-child', default='', help=argparse.SUPPRESS)
    options = parser.parse_args(argv)
    return options, building_option(parser, options.building)


def main(args: list[str] | None = None) -> int:
    """Run the benchmark; print the JSON line."""
    argv = sys.argv[1:] if args is None else args
    options, building = parse_args(argv)
    interrupts = Interrupts()
    interrupts.install()
    building_file = str(Path(options.building).resolve() if options.building
                        else default_building_path())
    cache_dir = Path(options.cache_dir) if options.cache_dir else default_cache_dir()
    out = Path(options.out) if options.out else Path(tempfile.mkdtemp(prefix='faults-'))
    out.mkdir(parents=True, exist_ok=True)
    if not prepare_policies(building, cache_dir, interrupts):
        return 1
    domains = iter(options.domains * 1000)
    start = time.monotonic()
    by_kind: dict[str, list[Run]] = {}
    gaps: list[float] = []
    runs: list[Run] = []
    # A child in the leader's network namespace runs only the namespaced kinds.
    kinds = [k for k in options.kinds if (k in NETNS_KINDS) == bool(options.netns_child)]
    spaces = {name: space_name(options.netns_child, name) for name in building.robot_names}
    for kind in kinds:
        for index in range(options.runs):
            if interrupts.count:
                break
            run, run_gaps = run_one(kind, index, options, building, building_file, cache_dir,
                                    out, next(domains), interrupts,
                                    spaces if kind in NETNS_KINDS else None)
            by_kind.setdefault(kind, []).append(run)
            runs.append(run)
            gaps += run_gaps
            progress(f'{kind} #{index} ({run.robot}{", ns " + run.ns if run.ns else ""}): '
                     f'latency {run.latency()}, reassigned {run.reassigned}, recovered '
                     f'{run.recovered}, {run.exit_reason}, Q-tables intact '
                     f'{run.qtables_intact}, false standbys {run.false_standbys}, died '
                     f'{run.nodes_died} ({time.monotonic() - start:.0f} s)')
    if options.netns_child:
        print(json.dumps({'runs': [asdict(r) for r in runs], 'gaps': gaps}))
        return 1 if interrupts.count else 0
    unavailable_kinds: dict[str, str] = {}
    netns_kinds = [k for k in options.kinds if k in NETNS_KINDS]
    if netns_kinds and options.runs and not interrupts.count:
        more, more_gaps, why = netns_runs(options, argv, netns_kinds, building, out, interrupts)
        unavailable_kinds = dict.fromkeys(netns_kinds, why) if why else {}
        for run in more:
            by_kind.setdefault(run.kind, []).append(run)
        runs += more
        gaps += more_gaps
    busy = busy_processes() if options.fault_free else []
    try:
        for index in range(options.fault_free):
            if interrupts.count:
                break
            run, run_gaps = run_one('none', index, options, building, building_file, cache_dir,
                                    out, next(domains), interrupts)
            runs.append(run)
            gaps += run_gaps
            progress(f'fault-free #{index} beside {len(busy)} busy processes: '
                     f'{run.exit_reason}, false standbys {run.false_standbys}, died '
                     f'{run.nodes_died} ({time.monotonic() - start:.0f} s)')
    finally:
        for process in busy:
            process.kill()
            process.wait()
    sent = dropped = None
    died_in_fuzz: list[str] = []
    if options.fuzz_s > 0 and not interrupts.count:
        sent, dropped, died_in_fuzz = fuzz_phase(options, building, building_file, cache_dir,
                                                 out, next(domains), interrupts)
        progress(f'fuzz: {sent} sent, {dropped} dropped, died {died_in_fuzz}')
    cpu, cpu_reason = leader_load(options, next(domains))
    progress(f'leader under 50 members: {cpu} {cpu_reason}')
    intruder_sent = intruder_accepted = control_taken = None
    accepted_by: dict[str, int] | None = None
    if options.intruder_s > 0 and not interrupts.count:
        intruder_sent, accepted_by, control_taken, died_in_intruder = intruder_phase(
            options, building, building_file, cache_dir, out, next(domains), interrupts)
        intruder_accepted = sum(accepted_by.values())
        died_in_fuzz += died_in_intruder
        progress(f'intruder: {intruder_sent} sent, {intruder_accepted} acted on, control '
                 f'taken {control_taken}, died {died_in_intruder}')
    gaps.sort()
    result: dict[str, object] = {
        'bench': 'faults', 'building': building.name, 'seed': options.seed,
        'real_time_factor': options.real_time_factor,
        'kinds': {kind: summarise(kind_runs) for kind, kind_runs in by_kind.items()},
        'unavailable_kinds': unavailable_kinds,
        'fault_free_missions': sum(r.kind == 'none' for r in runs),
        'busy_processes': len(busy),
        'false_standbys': sum(r.false_standbys for r in runs),
        'heartbeat_gap_p99_s': round(gaps[int(0.99 * (len(gaps) - 1))], 3) if gaps else None,
        'heartbeat_gap_max_s': round(gaps[-1], 3) if gaps else None,
        'bad_inputs_sent': sent, 'bad_inputs_dropped': dropped,
        'intruder_sent': intruder_sent, 'intruder_accepted': intruder_accepted,
        'intruder_accepted_by': accepted_by,
        'intruder_control_taken': control_taken,
        'nodes_died': sum(len(r.nodes_died) for r in runs) + len(died_in_fuzz),
        'leader_cpu_50_members': cpu, 'leader_cpu_reason': cpu_reason,
        'interrupted': bool(interrupts.count),
        'wall_s': round(time.monotonic() - start, 1)}
    if not options.out:
        shutil.rmtree(out, ignore_errors=True)
    else:
        progress(f'node logs in {out}')
    print(json.dumps(result))
    return 1 if interrupts.count else 0


if __name__ == '__main__':
    sys.exit(main())
