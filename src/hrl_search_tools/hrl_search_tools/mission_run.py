"""
The mission runner behind ``scripts/demo.sh`` (entry point :mod:`hrl_search_tools.mission`).

Start the team, watch it, stop it, report.

Solves (once, then cached) the policies every node will load, starts the leader, one
member per robot of the building and the sim as separate processes, as the bringup package's
``team.launch.yaml`` says (read with :mod:`hrl_search_tools.launch_file`: the installed
executables with the command lines ``ros2 launch`` would give them; the building, its
robots, the seed and the mission's cache, Q-table and key paths are the file's launch
arguments; each node's output goes to its log file in the run folder), watches the
mission until every
survivor is found, every robot is lost, or the timeout, stops every process it started
(also on Ctrl-C) and prints a summary, then one JSON object as the last line. ``--kill
ROBOT@SECONDS`` SIGKILLs a member's process at that sim time, to show the leader noticing.

The sim, which makes sim time and lights the fire, starts last, once the leader and every
member have loaded (their "ready" log lines, :data:`READY_LINES`), and holds its time at 0
until all their nodes have matched its clock (:func:`start_team`). Sim time 0 is then the
moment the whole team listens, as in the headless runner, not however long loading and
discovery took that time (which moved the team's first order between 3 and 8 s of sim
time from run to run, the fire burning meanwhile).

While it runs, a status line (sim time, survivors found, robots working / standby / lost,
last order) goes to stderr: redrawn in place on a terminal, a plain line every
``STATUS_PERIOD_S`` otherwise, so stdout's last line stays the JSON.

Interrupts are counted, never raised (:class:`hrl_search_tools.mission.Interrupts`): every
wait here is a short poll of the count.

Over 400 lines: starting, watching and stopping one mission share its processes and state.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import json
import math
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import threading
import time

from ament_index_python.packages import get_package_prefix, get_package_share_directory
from hrl_search_core.building import Building, BuildingError, default_building_path
from hrl_search_core.building import load_building
from hrl_search_core.leader import LeaderModelTooLarge, LumpedLeaderMDP
from hrl_search_core.leader_extension import team_leader_mdp
from hrl_search_core.mdp import ModelTooLarge
from hrl_search_core.member import MemberMDP
from hrl_search_core.policy_cache import (
    default_cache_dir, LEADER_POLICIES, leader_policy, member_values)
from hrl_search_core.team import order_source
from hrl_search_msgs.msg import Assignment, BlockStatus, GroundTruth
from hrl_search_ros.auth import default_key_file, make_key_file
from hrl_search_ros.heartbeat_thread import HEARTBEAT_NODE_SUFFIX
from hrl_search_tools.launch_file import LaunchFile, LaunchFileError
from hrl_search_tools.map_picture import draw_map
from hrl_search_tools.mission import Interrupts
from hrl_search_tools.mission_log import BadTruth, make_truth, MissionLog, Truth
from leader_node.leader import FRONTIER_POLICY, NO_POLICY, POLICY_KINDS
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
ORDERS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Assignments: latched by the leader, kept 10 deep here so quick successive orders all count."""
REPORTS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
STOP_GRACE_S = 15.0
PROGRESS_WIDTH = 30
STATUS_PERIOD_S = 10.0
SIM_PACKAGE = 'hrl_search_sim'
MEMBER_PACKAGE = 'member_node'
READY_LINES = {'leader_node': 'leading ', 'member_node': 'ready in block '}
"""Package -> the line its node logs when it has loaded and listens."""
READY_TIMEOUT_S = 120.0
"""How long to wait for the team to load before starting the sim anyway [s, wall time]."""
"""Wall time between two plain status lines when stderr is not a terminal [s]."""
ROBOT_ARG = re.compile(r'robot_(\d+)')
"""The team launch file's robot arguments, robot_1, robot_2, ...; ``none`` = no robot."""
NO_ROBOT = 'none'


def team_launch_file() -> Path:
    """Return the installed team launch file the demo starts its team from."""
    return Path(get_package_share_directory('hrl_search_bringup')) / 'launch' / \
        'team.launch.yaml'


def executable(package: str, name: str) -> str:
    """Return the installed executable of a package (what ``ros2 run`` execs)."""
    return str(Path(get_package_prefix(package)) / 'lib' / package / name)


@dataclass
class TeamProcess:
    """One node process of the mission, its output going to a log file."""

    name: str
    command: list[str]
    log_path: Path
    process: subprocess.Popen[bytes] | None = None
    package: str = ''
    """The node's package ('' = not a node of the team launch file)."""
    node: str = ''
    """The node's fully qualified name."""

    def start(self, extra_args: tuple[str, ...] = ()) -> None:
        """Start the process in its own session, so Ctrl-C reaches it only through us."""
        with open(self.log_path, 'wb') as log:
            self.process = subprocess.Popen([*self.command, *extra_args], stdout=log,
                                            stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, start_new_session=True)

    def signal(self, signum: int) -> None:
        """Send a signal to the process group, if it still runs."""
        if self.process is not None and self.process.poll() is None:
            os.killpg(self.process.pid, signum)

    def running(self) -> bool:
        """Return True while the process runs."""
        return self.process is not None and self.process.poll() is None

    def ready(self) -> bool:
        """Return True once the node logged its :data:`READY_LINES` line, or its process ended."""
        line = READY_LINES.get(self.package)
        if line is None or not self.running():
            return True
        return line in self.log_path.read_text(errors='replace')


def start_team(processes: list[TeamProcess], observer: Node, executor: SingleThreadedExecutor,
               interrupts: Interrupts) -> None:
    """
    Start every process; sim time runs once the whole team listens (the module docstring).

    The leader and the members first; the sim once each has logged its :data:`READY_LINES`
    line, told to hold sim time at 0 until every subscription to the clock the graph then
    shows (the team's nodes, a member's heartbeat node, ``observer``) has matched its
    clock. What is not ready within :data:`READY_TIMEOUT_S` is reported and the mission
    runs anyway, to show what it does.

    :param observer: the mission's own node, subscribed to the clock, which sees the graph.
    """
    sims = [p for p in processes if p.package == SIM_PACKAGE]
    for process in processes:
        if process not in sims and not interrupts.count:
            process.start()
    team = {p.node for p in processes if p.package in READY_LINES and p not in sims} | {
        p.node + HEARTBEAT_NODE_SUFFIX for p in processes if p.package == MEMBER_PACKAGE}
    clock = observer.resolve_topic_name('/clock')

    def listening() -> set[str]:
        return {f'{i.node_namespace.rstrip("/")}/{i.node_name}'
                for i in observer.get_subscriptions_info_by_topic(clock)}

    deadline = time.monotonic() + READY_TIMEOUT_S
    while not interrupts.count and time.monotonic() < deadline and not (
            all(p.ready() for p in processes) and team <= listening()):
        executor.spin_once(timeout_sec=0.05)
    if not interrupts.count and not all(p.ready() for p in processes):
        waiting = ', '.join(p.name for p in processes if not p.ready())
        sys.stderr.write(f'not ready after {READY_TIMEOUT_S:.0f} s: {waiting}; running the '
                         'mission anyway\n')
    subscribers = len(observer.get_subscriptions_info_by_topic(clock))
    for sim in sims:
        if not interrupts.count:
            sim.start(('-p', f'wait_for_clock_subscribers:={subscribers}'))


def stop_all(processes: list[TeamProcess], interrupts: Interrupts) -> None:
    """
    Stop every process: SIGINT to all, then SIGKILL to those still running after the grace.

    An interrupt during the grace period kills the rest at once. Returns when none runs.
    """
    for process in processes:
        process.signal(signal.SIGINT)
    seen = interrupts.count
    deadline = time.monotonic() + STOP_GRACE_S
    while any(p.running() for p in processes):
        if time.monotonic() >= deadline or interrupts.count > seen:
            for process in processes:
                process.signal(signal.SIGKILL)
        time.sleep(0.05)
    for process in processes:
        if process.process is not None:
            process.process.wait()


def kill_spec(text: str) -> tuple[str, float]:
    """Parse ``ROBOT@SECONDS`` for ``--kill``."""
    robot, _, seconds = text.partition('@')
    try:
        return robot, float(seconds)
    except ValueError:
        raise argparse.ArgumentTypeError(f'--kill takes ROBOT@SECONDS, got {text!r}') from None


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the demo's command line."""
    parser = argparse.ArgumentParser(
        prog='demo.sh', description='Run the hrl_search team on a building and report: sim, '
        'leader and one member per robot, each its own process.')
    parser.add_argument('--building', default='', metavar='FILE',
                        help='building YAML (default: the embedded paper building)')
    parser.add_argument('--seed', type=int, default=0, metavar='N',
                        help='seed of the world (layout, fire, destruction) and of exploration')
    parser.add_argument('--timeout', type=float, default=180.0, metavar='S',
                        help='give up after S seconds of wall time (default 180)')
    parser.add_argument('--kill', type=kill_spec, action='append', default=[],
                        metavar='ROBOT@SECONDS',
                        help='SIGKILL that member process at that sim time (repeatable)')
    parser.add_argument('--real-time-factor', type=float, default=2.0, metavar='X',
                        help='sim seconds per wall second (default 2)')
    parser.add_argument('--leader-policy', default=LEADER_POLICIES[0], choices=POLICY_KINDS,
                        help=f"the leader's policy (default {LEADER_POLICIES[0]}, eq. 8); "
                        f'{FRONTIER_POLICY} is the frontier leader, which needs no model: '
                        f'for teams too large for the leader MDP; {NO_POLICY} gives rule '
                        'orders only')
    parser.add_argument('--run-dir', default='', metavar='DIR',
                        help='where node logs and the map go (default: runs/<time>-seed<N>)')
    parser.add_argument('--cache-dir', default='', metavar='DIR',
                        help='policy and Q-table cache (default: $XDG_CACHE_HOME/hrl_search)')
    parser.add_argument('--namespace', default='', metavar='NS',
                        help="the team's namespace, absolute (/fleet; default: the root): "
                        'robots in NS/<robot>, the clock on NS/clock')
    parser.add_argument('--record', default='', metavar='FILE.mcap',
                        help='record every topic of the mission to an MCAP file (a relative '
                        'path is under the repository root, where demo.sh runs)')
    return parser.parse_args(argv)


def announce_solve(what: str, expected_s: float, work: threading.Thread,
                   interrupts: Interrupts) -> bool:
    """
    Run ``work``; if it takes more than a second, show its progress on stderr.

    The bar is scaled to the expected time (the solvers report no progress); on a
    terminal it is redrawn in place, elsewhere only the start and the end are written.

    :return: True when the work finished, False when an interrupt came first (the work, a
        daemon thread, is abandoned; its cache file is written atomically or not at all).
    """
    start = time.monotonic()
    work.daemon = True
    work.start()
    work.join(1.0)
    if work.is_alive() and not sys.stderr.isatty():
        sys.stderr.write(f'{what}, about {expected_s:.0f} s...\n')
    while work.is_alive():
        if interrupts.count:
            sys.stderr.write(f'\n{what}: interrupted\n')
            return False
        work.join(0.5)
        if sys.stderr.isatty():
            elapsed = time.monotonic() - start
            bar = '#' * int(min(elapsed / expected_s, 0.99) * PROGRESS_WIDTH)
            sys.stderr.write(f'\r{what} [{bar:<{PROGRESS_WIDTH}}] {elapsed:4.0f} s')
            sys.stderr.flush()
    if time.monotonic() - start > 1.0:
        sys.stderr.write(f'\r{what} [{"#" * PROGRESS_WIDTH}] done in '
                         f'{time.monotonic() - start:.0f} s, cached\n')
    return True


def prepare_policies(building: Building, cache_dir: Path, interrupts: Interrupts,
                     leader_kind: str = LEADER_POLICIES[0]) -> bool:
    """
    Solve the member and leader models once (cached) before the nodes load them.

    :param leader_kind: the leader's policy; only those of ``LEADER_POLICIES`` have a
        model to solve (the frontier leader and the rules read none).
    :return: False if interrupted.
    :raises ModelTooLarge: before any solving, for a team too large for the leader (with
        a leader policy that has a model) or partitions too large for the member.
    """
    # Refuses a too-large team before the member solve.
    leader = team_leader_mdp(building) if leader_kind in LEADER_POLICIES else None
    member = MemberMDP(building)
    member.check_size()
    work = threading.Thread(target=member_values, args=(member,),
                            kwargs={'cache_dir': cache_dir})
    if not announce_solve(f'one-time solve of the member MDP ({member.n_states:,} states)',
                          5.0, work, interrupts):
        return False
    if leader is None:
        return True
    # What the leader node loads: the trained table, its errors and the reference table.
    work = threading.Thread(target=leader_policy, args=(leader, leader_kind, 0.0),
                            kwargs={'cache_dir': cache_dir})
    alike = ', robots alike' if isinstance(leader, LumpedLeaderMDP) else ''
    how = 'eq. (8) training' if leader_kind == 'q_learning' else 'value iteration'
    return announce_solve(f'one-time {how} of the leader policy '
                          f'({leader.n_states:,} states{alike})', 10.0, work, interrupts)


class StatusDisplay:
    """The live status line on stderr: in place on a terminal, periodic plain lines else."""

    def __init__(self) -> None:
        """Write nothing yet."""
        self.tty = sys.stderr.isatty()
        self._last = -math.inf
        self._shown = ''

    def show(self, line: str) -> None:
        """Show the status (on a terminal at most 5 times a second)."""
        now = time.monotonic()
        if now - self._last < (0.2 if self.tty else STATUS_PERIOD_S) or line == self._shown:
            return
        self._last, self._shown = now, line
        sys.stderr.write(f'\r\x1b[K{line}' if self.tty else f'{line}\n')
        sys.stderr.flush()

    def end(self) -> None:
        """Finish the in-place line, so what follows starts on a line of its own."""
        if self.tty and self._shown:
            sys.stderr.write('\n')
            sys.stderr.flush()


def team_key() -> Path:
    """Return the team key file, written (mode 600) on the first run when there is none."""
    path = default_key_file()
    if make_key_file(path):
        sys.stderr.write(f"made the team key {path} (mode 600): it signs the team's messages\n")
    return path


def team_launch(building: Building, options: argparse.Namespace, building_file: str,
                cache_dir: Path, ns: str = '', qtables: Path | None = None) -> LaunchFile:
    """
    Return the team launch file read with the mission's launch arguments.

    :param ns: the team's namespace ('' = the root, else e.g. '/team_a'; /clock remapped).
    :param qtables: the members' Q-table folder (default: the cache's, per building).
    :raises LaunchFileError: if the building has more robots than the file has arguments.
    """
    path = team_launch_file()
    slots = sorted((int(m.group(1)) for m in map(ROBOT_ARG.fullmatch, LaunchFile(path).args)
                    if m), reverse=True)
    robots = building.robot_names
    if len(robots) > len(slots):
        raise LaunchFileError(f'{path.name} starts at most {len(slots)} robots; building '
                              f'{building.name!r} has {len(robots)}')
    given = {f'robot_{k}': NO_ROBOT for k in slots}
    given.update({f'robot_{k}': name for k, name in enumerate(robots, 1)})
    # The leader and members sign their heartbeats, reports and orders with the team key.
    given.update(namespace=ns, building_file=building_file, seed=str(options.seed),
                 real_time_factor=str(options.real_time_factor), cache_dir=str(cache_dir),
                 leader_policy=options.leader_policy,
                 qtable_dir=str(qtables or cache_dir / 'qtables' / building.name),
                 team_key_file=str(team_key()))
    return LaunchFile(path, given)


def team_processes(building: Building, options: argparse.Namespace, building_file: str,
                   cache_dir: Path, run_dir: Path, ns: str = '',
                   qtables: Path | None = None) -> list[TeamProcess]:
    """
    Return the sim, leader and member processes the team launch file starts.

    A member's process is named after its robot (its namespace's last token).

    :param ns: the team's namespace ('' = the root, else e.g. '/team_a'; /clock remapped).
    :param qtables: the members' Q-table folder (default: the cache's, per building).
    :raises LaunchFileError: if the building has more robots than the file has arguments.
    """
    processes = []
    for node in team_launch(building, options, building_file, cache_dir, ns,
                            qtables).all_nodes():
        package, name = node.attributes['pkg'], node.attributes['name']
        fqn = f'{node.namespace.rstrip("/")}/{name}'
        if package == MEMBER_PACKAGE:
            name = node.namespace.rsplit('/', 1)[-1]
        processes.append(TeamProcess(name, [executable(package, node.attributes['exec']),
                                            '--ros-args', *node.ros_args()],
                                     run_dir / f'{name}.log', package=package, node=fqn))
    if options.record:
        # First, so it subscribes before the team talks; stopped (SIGINT) like the nodes.
        processes.insert(0, TeamProcess('recorder', [executable('hrl_search_tools', 'record'),
                                                     str(Path(options.record).resolve())],
                                        run_dir / 'recorder.log'))
    return processes


def truth_of(building: Building, message: GroundTruth, sim_time_s: float) -> Truth:
    """
    Return the pure Truth of a GroundTruth message.

    :raises BadTruth: if the message does not fit the building (see ``make_truth``).
    """
    return make_truth(building, sim_time_s, message.step, message.block_partition,
                      message.block_number, message.block_status, message.survivor_present,
                      message.robot_names, message.robot_partition, message.robot_block,
                      message.robot_alive, message.robot_moves)


class MissionObserver(Node):
    """Listen to the mission (ground truth, reports, orders) and fill a MissionLog."""

    def __init__(self, building: Building, context: Context, ns: str = '') -> None:
        """
        Subscribe to the team's topics.

        :param ns: the team's namespace ('' = the root); the context's arguments remap
            /clock to the team's clock.
        """
        super().__init__('mission', context=context,
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
        self.building = building
        self.log = MissionLog(building)
        self.create_subscription(GroundTruth, f'{ns}/sim/ground_truth', self._on_truth,
                                 LATCHED)
        for name in building.robot_names:
            self.create_subscription(BlockStatus, f'{ns}/{name}/block_status',
                                     self._on_report, REPORTS)
            self.create_subscription(Assignment, f'{ns}/{name}/assignment', self._on_order,
                                     ORDERS)

    def sim_time_s(self) -> float:
        """Return the current sim time [s]."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_truth(self, message: GroundTruth) -> None:
        stamp = message.header.stamp
        try:
            truth = truth_of(self.building, message, stamp.sec + stamp.nanosec * 1e-9)
        except BadTruth as error:
            self.log.dropped['ground_truth'] += 1
            self.get_logger().warning(f'dropped a ground truth message: {error}',
                                      throttle_duration_sec=5.0)
            return
        self.log.on_truth(truth)

    def _on_report(self, message: BlockStatus) -> None:
        stamp = message.header.stamp
        self.log.on_report((message.partition, message.block), message.status,
                           message.survivor_seen, stamp.sec + stamp.nanosec * 1e-9)

    def _on_order(self, message: Assignment) -> None:
        stamp = message.header.stamp
        self.log.on_order(message.robot_name, stamp.sec + stamp.nanosec * 1e-9,
                          order_source(message.reason), message.detail,
                          message.mode == Assignment.MODE_STANDBY, message.partition)


def run(options: argparse.Namespace, interrupts: Interrupts) -> tuple[dict[str, object], str]:
    """Run one mission; return its summary and a human-readable report."""
    building_file = str(Path(options.building).resolve() if options.building
                        else default_building_path())
    building = load_building(building_file)
    for robot, _ in options.kill:
        building.robot(robot)
    cache_dir = Path(options.cache_dir) if options.cache_dir else default_cache_dir()
    run_dir = Path(options.run_dir or Path('runs') /
                   f'{time.strftime("%Y%m%d-%H%M%S")}-seed{options.seed}')
    run_dir.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    processes: list[TeamProcess] = []
    observer: MissionObserver | None = None
    context = Context()
    exit_reason = 'interrupted'
    display = StatusDisplay()
    try:
        if not interrupts.count and prepare_policies(building, cache_dir, interrupts,
                                                     options.leader_policy):
            ns = options.namespace.rstrip('/')
            processes = team_processes(building, options, building_file, cache_dir, run_dir,
                                       ns)
            members = {p.name: p for p in processes if p.name in building.robot_names}
            kills = sorted((seconds, robot) for robot, seconds in options.kill)
            # Our own signal handling (Interrupts), not rclpy's: it would raise anywhere.
            rclpy.init(args=['--ros-args', '-r', f'/clock:={ns}/clock'] if ns else None,
                       context=context, signal_handler_options=SignalHandlerOptions.NO)
            observer = MissionObserver(building, context, ns)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(observer)
            start_team(processes, observer, executor, interrupts)
            start = time.monotonic()
            exit_reason = 'timeout'
            while time.monotonic() - start < options.timeout:
                if interrupts.count:
                    exit_reason = 'interrupted'
                    break
                executor.spin_once(timeout_sec=0.1)
                while kills and observer.sim_time_s() >= kills[0][0]:
                    _, robot = kills.pop(0)
                    members[robot].signal(signal.SIGKILL)
                    observer.log.killed.add(robot)
                display.show(observer.log.status_line(observer.sim_time_s()))
                reason = observer.log.exit_reason()
                if reason is not None:
                    exit_reason = reason
                    break
    finally:
        display.end()
        if processes:
            sys.stderr.write(f'{exit_reason}: stopping {len(processes)} processes...\n')
        stop_all(processes, interrupts)
        if observer is not None:
            observer.destroy_node()
        rclpy.try_shutdown(context=context)
    log = observer.log if observer is not None else MissionLog(building)
    truth = log.truth
    map_png = draw_map(building, truth.block_status if truth else {}, log.believed, log.tracks,
                       {b: b in log.found for b in building.survivors}, run_dir / 'map.png')
    summary = log.summary(exit_reason, time.monotonic() - start, str(map_png))
    report = (f'{summary["exit_reason"]}: {summary["survivors_found"]} of '
              f'{summary["survivors_total"]} survivors found in {summary["sim_time_s"]} s sim '
              f'({summary["wall_time_s"]} s wall); robots lost: '
              f'{", ".join(log.robots_lost) or "none"}; standby orders: '
              f'{len(log.standby_events)}; {log.frames_classified} frames classified, '
              f'accuracy {summary["classification_accuracy"]}; map {map_png}; '
              f'node logs in {run_dir}')
    return summary, report


def main(args: list[str] | None, interrupts: Interrupts) -> int:
    """Run the demo; return 0 when every survivor was found."""
    options = parse_args(sys.argv[1:] if args is None else args)
    try:
        summary, report = run(options, interrupts)
    except (BuildingError, FileNotFoundError, KeyError, LaunchFileError,
            ModelTooLarge) as error:
        way_out = (f'; here, demo.sh --leader-policy {FRONTIER_POLICY} (or {NO_POLICY})'
                   if isinstance(error, LeaderModelTooLarge) else '')
        print(f'demo: {error}{way_out}', file=sys.stderr)
        return 2
    print(report)
    print(json.dumps(summary))
    return 0 if summary['exit_reason'] == 'all survivors found' else 1
