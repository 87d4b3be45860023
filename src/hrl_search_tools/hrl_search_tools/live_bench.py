"""
The live mission benchmark: the real node graph, one demo mission per seed, in sequence.

    scripts/bench.sh live --missions N [--building FILE] [--keep-tables] [--first-seed S]
                          [--repeat K] [--leader-policy KIND]

Each mission is the demo itself (the installed ``mission`` entry point of
``scripts/demo.sh``, run as a subprocess: sim, leader and one member per robot, each its
own process) on a DDS domain of its own (``--domain`` for the first, then one claimed free
for each mission, :mod:`hrl_search_tools.domains`: no test or other bench shares it), so a
straggler of one mission is never heard in the next. Beside it, on the same domain, a
probe node of this process listens to what the demo does not report: the ground truth
(when each robot was destroyed, the team's energy), every order with its reason, and each
camera frame and the move that answers it.

Caches: every mission starts from fresh member Q-tables (a new user's first run) unless
``--keep-tables``, when all missions share one cache, so mission k starts from the tables
missions before it left (learning over missions). The solved policies (member values,
leader Q), pure functions of the building, are solved once per run (the first mission,
``prepare_s``) and linked into each later mission's fresh cache.

Prints a table, progress on stderr, and as its last line one JSON object with the fields
of ``scripts/bench.sh mission`` (computed by the same :func:`mission_bench.summarise`) plus
``false_standbys`` and ``frame_to_move_ms_p50`` / ``_p99`` (see :class:`LiveProbe`),
``fire_same_as_headless`` per mission (the live fire against the headless world of the
same seed, :func:`headless_fire`) and ``foreign_traffic`` per mission (a second publisher
of the clock, the truth or the team state: another team on the domain). With ``--repeat
K`` every seed runs K times (all seeds, then all again, each from fresh tables) and
``repeated`` says how many seeds gave the same events every time (:func:`repeated`: the
demo's ``events``, arrivals, fire, losses, finds and orders with their sim times).

Over 400 lines: the probe node and the per-mission bookkeeping belong together.
"""

from __future__ import annotations

import argparse
from collections import Counter
from contextlib import ExitStack
from dataclasses import dataclass, field
from functools import partial
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import time

from ament_index_python.packages import get_package_prefix
from hrl_search_core.building import BlockId, Building, default_building_path
from hrl_search_core.mission.runner import MissionResult
from hrl_search_core.policy_cache import LEADER_POLICIES
from hrl_search_core.team import order_source
from hrl_search_core.vocabulary import Reason
from hrl_search_core.world_model import dynamics_rngs, WorldModel
from hrl_search_msgs.msg import Assignment, GroundTruth, MoveCommand
from hrl_search_tools.domains import claim_domain
from hrl_search_tools.mission_bench import summarise
from hrl_search_tools.options import building_option
from leader_node.leader import FRONTIER_POLICY
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy)
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import Image

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
ORDERS = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Assignments: latched by the leader, kept deep here so quick successive orders all count."""
TRUTHS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Ground truth: latched by the sim; kept deep here so no world step is missed."""
MOVES = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE)
FRAMES_KEPT = 64
"""Frame arrival times kept per robot, to match the moves that answer them."""
STOP_MARGIN_S = 60.0
"""Wall time a mission may run past its own --timeout (solve, start, shutdown) [s]."""
SINGLE_PUBLISHER = ('/clock', '/sim/ground_truth', '/leader/team_state')
"""Topics one node of the mission publishes: a second publisher is a stranger on the domain."""
LIVE_TEAMS = {LEADER_POLICIES[0]: 'proposed', 'mdp': 'mdp/proposed',
              FRONTIER_POLICY: f'{FRONTIER_POLICY}/proposed'}
"""The live team by its leader's ``policy`` (the demo's ``--leader-policy``), named as in
the headless benchmark, whose figures for that name are the ones to set beside it: the
members are eq. 8's either way."""
DEFAULT_POLICY = LIVE_TEAMS[LEADER_POLICIES[0]]
"""The live default team's policy (eq. 8 leader and members)."""
DECISIONS_NOT_MEASURED = ('the nodes do not publish their decision times; the headless '
                          'benchmark measures the same decision code')


def stamp_ns(stamp: object) -> int:
    """Return a builtin_interfaces/Time as integer nanoseconds."""
    return int(getattr(stamp, 'sec')) * 1_000_000_000 + int(getattr(stamp, 'nanosec'))


@dataclass
class ProbeRecord:
    """What the probe heard of one mission."""

    destroyed_at: dict[str, float] = field(default_factory=dict)
    """Robot -> sim time of the first ground truth that shows it destroyed [s]."""
    energy: dict[str, float] = field(default_factory=dict)
    """Robot -> battery left in the latest ground truth [fraction]."""
    orders: dict[str, int] = field(default_factory=dict)
    """Orders heard, by source (``team.order_source``, as the headless runner names them)."""
    standbys: list[tuple[str, float, str]] = field(default_factory=list)
    """(robot, sim time, reason) of every standby order heard."""
    frame_to_move_wall_ms: list[float] = field(default_factory=list)
    first_clock_wall_s: float | None = None
    fire_steps: dict[BlockId, int] = field(default_factory=dict)
    """Block -> the world step of the first ground truth that shows it burning."""
    last_step: int = 0
    publishers_max: dict[str, int] = field(default_factory=dict)
    """Topic -> the most publishers seen on it; more than one is another team's traffic."""


class LiveProbe(Node):
    """
    Listen to a running mission: truth, orders, frames and the moves that answer them.

    Frame to move: a member answers each camera frame with one move whose stamp is the
    frame's stamp (see ``member.py``, ``_send_move``). The probe notes the wall time each
    frame arrives here and, when the move with that stamp arrives, the wall time between
    the two (``frame_to_move_wall_ms``: the member's classification and decision and the
    move's DDS hop, on the probe's clock, so no clocks of two processes are compared).
    Wall time, not sim time: the sim clock advances in ticks of 40 ms at 2x, coarser than
    what is measured.
    """

    def __init__(self, building: Building, context: Context) -> None:
        """Subscribe to the ground truth and to each robot's orders, frames and moves."""
        super().__init__('live_bench_probe', context=context,
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
        self.record = ProbeRecord()
        self._frames: dict[str, dict[int, float]] = {n: {} for n in building.robot_names}
        self.create_subscription(GroundTruth, '/sim/ground_truth', self._on_truth, TRUTHS)
        for name in building.robot_names:
            self.create_subscription(Assignment, f'/{name}/assignment', self._on_order, ORDERS)
            self.create_subscription(
                Image, f'/{name}/camera/image_raw',
                partial(self._on_frame, name),
                qos_profile_sensor_data)
            self.create_subscription(
                MoveCommand, f'/{name}/cmd_move',
                partial(self._on_move, name), MOVES)

    def sim_time_ns(self) -> int:
        """Return the probe's sim time [ns] (0 before the first /clock)."""
        now = self.get_clock().now().nanoseconds
        if now > 0 and self.record.first_clock_wall_s is None:
            self.record.first_clock_wall_s = time.monotonic()
        return now

    def count_publishers_of(self, topics: tuple[str, ...]) -> None:
        """Note how many publishers each topic has (one sim, one leader are expected)."""
        seen = self.record.publishers_max
        for topic in topics:
            seen[topic] = max(seen.get(topic, 0), self.count_publishers(topic))

    def _on_truth(self, message: GroundTruth) -> None:
        now_s = stamp_ns(message.header.stamp) * 1e-9
        for name, alive, energy in zip(message.robot_names, message.robot_alive,
                                       message.robot_energy):
            if not alive:
                self.record.destroyed_at.setdefault(name, now_s)
            self.record.energy[name] = float(energy)
        for p, b, status in zip(message.block_partition, message.block_number,
                                message.block_status):
            if status == GroundTruth.STATUS_HAZARDOUS:
                self.record.fire_steps.setdefault((int(p), int(b)), int(message.step))
        self.record.last_step = max(self.record.last_step, int(message.step))

    def _on_order(self, message: Assignment) -> None:
        reason = order_source(message.reason)
        self.record.orders[reason] = self.record.orders.get(reason, 0) + 1
        if message.mode == Assignment.MODE_STANDBY:
            self.record.standbys.append(
                (message.robot_name, stamp_ns(message.header.stamp) * 1e-9, reason))

    def _on_frame(self, robot: str, message: Image) -> None:
        frames = self._frames[robot]
        frames[stamp_ns(message.header.stamp)] = time.monotonic()
        if len(frames) > FRAMES_KEPT:
            del frames[min(frames)]

    def _on_move(self, robot: str, message: MoveCommand) -> None:
        stamp = stamp_ns(message.header.stamp)
        arrived = self._frames.get(robot, {}).pop(stamp, None)
        if arrived is None:
            return  # the frame was not heard here (best effort) or the move is not a frame's
        self.record.frame_to_move_wall_ms.append((time.monotonic() - arrived) * 1e3)


def false_standbys(record: ProbeRecord, killed: set[str]) -> list[tuple[str, float, str]]:
    """
    Return the standby orders given to robots that were alive and running at the time.

    A standby for heartbeat loss is false unless the truth shows the robot destroyed by
    then, or the bench stopped it (``killed``; none in this benchmark). Standby for a
    fault or low fuel is the robot's own report and is not counted.
    """
    false = []
    for robot, at_s, reason in record.standbys:
        if reason != order_source(Reason.HEARTBEAT_LOST) or robot in killed:
            continue
        destroyed = record.destroyed_at.get(robot)
        if destroyed is None or destroyed > at_s:
            false.append((robot, at_s, reason))
    return false


def headless_fire(building: Building, seed: int, steps: int) -> dict[BlockId, int]:
    """
    Return the fire of the headless world of ``seed``: block -> the step it burns from.

    The fire's draws are a stream of their own (``world_model.DynamicsRngs.fire``) that
    the robots do not touch, so the live sim of the same seed must burn the same way.
    """
    world = WorldModel(building)
    rngs = dynamics_rngs(seed)
    fire = dict.fromkeys(world.burning, 0)
    for _ in range(steps):
        for block in world.step(rngs).ignited:
            fire[block] = world.steps
    return fire


def percentile(values: list[float], q: float) -> float | None:
    """Return the q-quantile of values (None if there are none), rounded to 0.1."""
    if not values:
        return None
    return round(float(np.percentile(values, q * 100)), 1)


@dataclass
class LiveMission:
    """One live mission's outcome: the demo's JSON and what the probe heard."""

    seed: int
    domain: int
    summary: dict[str, object]
    record: ProbeRecord
    wall_s: float
    ready_s: float | None
    """Wall time from the demo's start to the first sim clock heard (solve, start) [s]."""
    false: list[tuple[str, float, str]]
    policy: str = DEFAULT_POLICY
    """The team's name in the headless benchmark (:data:`LIVE_TEAMS`)."""

    def same_fire_as_headless(self, building: Building) -> bool | None:
        """Return whether the live fire matched the headless world's (None: no truth)."""
        if not self.record.last_step:
            return None
        fire = self.record.fire_steps
        # Blocks burning from the start are seen in the first truth, whatever its step.
        live = {block: 0 if block in building.hazards else step for block, step in fire.items()}
        return live == headless_fire(building, self.seed, self.record.last_step)

    def result(self, building: Building) -> MissionResult:
        """Return the mission as the headless benchmark's MissionResult."""
        found = int(self.summary.get('survivors_found', 0))  # type: ignore[call-overload]
        total = int(self.summary.get('survivors_total',  # type: ignore[call-overload]
                                     len(building.survivors)))
        sim_s = float(self.summary.get('sim_time_s', 0.0))  # type: ignore[arg-type]
        lost = self.summary.get('robots_lost', [])
        assert isinstance(lost, list)
        return MissionResult(
            policy=self.policy, seed=self.seed, survivors_total=total,
            survivors_found=found, time_to_all_s=sim_s if found == total else None,
            sim_time_s=sim_s, exit_reason=str(self.summary.get('exit_reason', 'no summary')),
            robots_lost=len(lost),
            energy_used=round(sum(1.0 - e for e in self.record.energy.values()), 6),
            orders_by_source=dict(self.record.orders))


def run_mission(building: Building, building_file: str, seed: int, domain: int,
                cache_dir: Path, run_dir: Path, options: argparse.Namespace) -> LiveMission:
    """Run the demo for one seed on its own domain, with the probe beside it."""
    command = [str(Path(get_package_prefix('hrl_search_tools')) / 'lib' / 'hrl_search_tools'
                   / 'mission'), '--building', building_file, '--seed', str(seed),
               '--timeout', str(options.timeout), '--run-dir', str(run_dir),
               '--cache-dir', str(cache_dir), '--leader-policy', options.leader_policy]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    context = Context()
    rclpy.init(context=context, domain_id=domain,
               signal_handler_options=SignalHandlerOptions.NO)
    probe = LiveProbe(building, context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    start = time.monotonic()
    with open(run_dir / 'demo.log', 'wb') as log:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=log,
                                   stdin=subprocess.DEVNULL, env=env)
    try:
        deadline = start + options.timeout + STOP_MARGIN_S
        next_count = start
        while process.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            probe.sim_time_ns()
            if time.monotonic() >= next_count:
                probe.count_publishers_of(SINGLE_PUBLISHER)
                next_count += 1.0
        if process.poll() is None:
            process.terminate()  # the demo stops its team on SIGTERM and still reports
        output, _ = process.communicate(timeout=STOP_MARGIN_S)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        probe.destroy_node()
        rclpy.try_shutdown(context=context)
    text = output.decode(errors='replace').strip()
    (run_dir / 'demo.out').write_text(text + '\n')
    try:
        summary = json.loads(text.splitlines()[-1]) if text else {}
    except json.JSONDecodeError:
        summary = {}
    record = probe.record
    ready = record.first_clock_wall_s
    return LiveMission(seed, domain, summary, record, time.monotonic() - start,
                       None if ready is None else round(ready - start, 1),
                       false_standbys(record, set()), LIVE_TEAMS[options.leader_policy])


def repeated(missions: list[LiveMission]) -> dict[str, object]:
    """
    Return how many seeds repeated: the same events, in the same order, in every run.

    Events are the demo's ``events`` (``<sim time> s: <what>``); runs agree when the
    sequences of what happened match. An order's stamp is the leader's clock when it sent
    it, which a loaded machine can put a tick (0.04 s) later, so times are compared apart:
    ``time_difference_max_s`` over the seeds that agree.

    :return: ``seeds``, ``runs_per_seed``, ``same_events`` (seeds whose runs all agree),
        ``time_difference_max_s`` and ``differing_seeds``: for each, the first event where
        two runs part.
    """
    runs: dict[int, list[list[tuple[float, str]]]] = {}
    for mission in missions:
        lines = mission.summary.get('events')
        events = [(float(t), what) for t, what in (
            str(line).split(' s: ', 1) for line in lines)] if isinstance(lines, list) else []
        runs.setdefault(mission.seed, []).append(events)
    differing: dict[str, list[str]] = {}
    drift = 0.0
    for seed, seen in runs.items():
        first = [what for _, what in seen[0]]
        for other in seen[1:]:
            if [what for _, what in other] != first:
                at = next((i for i, (a, b) in enumerate(zip(seen[0], other)) if a[1] != b[1]),
                          min(len(seen[0]), len(other)))
                differing[str(seed)] = [f'{e[at][0]:.2f} s: {e[at][1]}' if at < len(e)
                                        else '(ended)' for e in (seen[0], other)]
                break
            drift = max([drift] + [abs(a[0] - b[0]) for a, b in zip(seen[0], other)])
    return {'seeds': len(runs), 'runs_per_seed': max(len(v) for v in runs.values()),
            'same_events': len(runs) - len(differing), 'time_difference_max_s': round(drift, 2),
            'differing_seeds': differing}


def link_policies(source: Path, target: Path) -> None:
    """Link the solved policies (files, not the Q-table folder) of one cache into another."""
    target.mkdir(parents=True, exist_ok=True)
    for path in source.iterdir():
        if path.is_file() and not (target / path.name).exists():
            (target / path.name).symlink_to(path.resolve())


def summarise_live(building: Building, missions: list[LiveMission], prepare_s: float,
                   keep_tables: bool) -> dict[str, object]:
    """Return the live figures: the headless benchmark's fields and the live ones."""
    figures = summarise([m.result(building) for m in missions], prepare_s)
    figures['decision_us_reason'] = DECISIONS_NOT_MEASURED
    wall = [x for m in missions for x in m.record.frame_to_move_wall_ms]
    figures.update({
        'false_standbys': sum(len(m.false) for m in missions),
        'standby_orders': sum(len(m.record.standbys) for m in missions),
        'frame_to_move_ms_p50': percentile(wall, 0.5),
        'frame_to_move_ms_p99': percentile(wall, 0.99),
        'frame_to_move_clock': 'wall, at the probe: frame arrival to the arrival of the '
                               'move with its stamp',
        'frames_matched': len(wall),
        'tables': 'kept over missions' if keep_tables else 'fresh per mission',
        'exit_reasons': dict(sorted(Counter(
            str(m.summary.get('exit_reason', 'no summary')) for m in missions).items())),
        'ready_s_per_mission': [m.ready_s for m in missions],
        'wall_s_per_mission': [round(m.wall_s, 1) for m in missions],
        'fire_same_as_headless': [m.same_fire_as_headless(building) for m in missions],
        'foreign_traffic': [any(n > 1 for n in m.record.publishers_max.values())
                            for m in missions],
    })
    return figures


def table(building: Building, missions: list[LiveMission]) -> str:
    """Return one line per mission."""
    lines = [f'{"seed":>4} {"domain":>6} {"found":>5} {"sim s":>7} {"lost":>4} '
             f'{"standby":>7} {"false":>5} {"f2m p50 ms":>10} {"fire=headless":>13} '
             f'{"wall s":>7}  exit']
    for m in missions:
        s = m.summary
        lost = s.get('robots_lost', [])
        assert isinstance(lost, list)
        lines.append(
            f'{m.seed:>4} {m.domain:>6} '
            f'{str(s.get("survivors_found", "-")) + "/" + str(s.get("survivors_total", "-")):>5} '
            f'{s.get("sim_time_s", "-")!s:>7} {len(lost):>4} {len(m.record.standbys):>7} '
            f'{len(m.false):>5} {percentile(m.record.frame_to_move_wall_ms, 0.5)!s:>10} '
            f'{m.same_fire_as_headless(building)!s:>13} {m.wall_s:>7.1f}  '
            f'{s.get("exit_reason", "no summary (see demo.log)")}')
    return '\n'.join(lines)


def main(args: list[str] | None = None) -> int:
    """Run the live missions; print the table and the JSON line."""
    parser = argparse.ArgumentParser(
        prog='bench.sh live', description='Run missions of the real node graph (the demo), '
        'one per seed, in sequence, each on its own DDS domain, and report the mission '
        "benchmark's figures for the live team.")
    parser.add_argument('--missions', type=int, default=3, metavar='N',
                        help='missions, seeds first-seed .. first-seed + N - 1 (default 3)')
    parser.add_argument('--building', default='', metavar='FILE',
                        help='building YAML (default: the embedded paper building)')
    parser.add_argument('--keep-tables', action='store_true',
                        help="carry the members' Q-tables from mission to mission "
                             '(default: fresh tables for every mission)')
    parser.add_argument('--first-seed', type=int, default=0, metavar='S',
                        help='seed of the first mission (default 0)')
    parser.add_argument('--timeout', type=float, default=180.0, metavar='S',
                        help="each mission's wall-time limit, the demo's --timeout "
                             '(default 180)')
    parser.add_argument('--domain', type=int, default=None, metavar='D',
                        help='DDS domain of the first mission (default: a free one); every '
                             'other mission claims a free domain for its run '
                             '(hrl_search_tools.domains)')
    parser.add_argument('--run-dir', default='', metavar='DIR',
                        help="where each mission's logs and map go (default: "
                             'runs/live-<time>)')
    parser.add_argument('--repeat', type=int, default=1, metavar='K',
                        help='run every seed K times (all seeds, then all again), each '
                             'from fresh tables, and report how many repeated their events '
                             '(default 1)')
    parser.add_argument('--leader-policy', default=LEADER_POLICIES[0], choices=LIVE_TEAMS,
                        help=f"the leader's policy, the demo's --leader-policy (default "
                             f'{LEADER_POLICIES[0]}); {FRONTIER_POLICY} for a team too '
                             'large for the leader MDP')
    options = parser.parse_args(sys.argv[1:] if args is None else args)
    if options.missions < 1:
        parser.error('--missions must be at least 1')
    if options.repeat < 1:
        parser.error('--repeat must be at least 1')
    if options.repeat > 1 and options.keep_tables:
        parser.error('--repeat runs each seed from fresh tables; it does not go with '
                     '--keep-tables')
    building_file = str(Path(options.building).resolve() if options.building
                        else default_building_path())
    building = building_option(parser, building_file)
    run_root = Path(options.run_dir or Path('runs') / f'live-{time.strftime("%Y%m%d-%H%M%S")}')
    run_root.mkdir(parents=True, exist_ok=True)
    shared = run_root / 'cache'
    seeds = range(options.first_seed, options.first_seed + options.missions)
    plan = [(seed, run) for run in range(1, options.repeat + 1) for seed in seeds]
    missions: list[LiveMission] = []
    prepare_s = 0.0
    start = time.monotonic()
    claims = ExitStack()
    for index, (seed, run) in enumerate(plan):
        cache = shared if options.keep_tables or index == 0 else run_root / f'cache-{index}'
        if cache != shared:
            link_policies(shared, cache)
        run_dir = run_root / (f'seed{seed}' if options.repeat == 1 else f'seed{seed}-{run}')
        run_dir.mkdir(parents=True, exist_ok=True)
        # The caller's domain for the first mission; a claimed one for every other
        # (hrl_search_tools.domains), held to the end, so no test or bench shares it and no
        # straggler of one mission is heard in the next.
        given = index == 0 and options.domain is not None
        domain = options.domain if given else claims.enter_context(claim_domain())
        print(f'mission {index + 1}/{len(plan)}: seed {seed} on domain {domain}...',
              file=sys.stderr, flush=True)
        mission = run_mission(building, building_file, seed, domain, cache, run_dir, options)
        if index == 0 and mission.ready_s is not None:
            prepare_s = mission.ready_s  # the first mission solves the policies (fresh cache)
        missions.append(mission)
        print(f'  {mission.summary.get("exit_reason", "no summary")}: '
              f'{mission.summary.get("survivors_found", "-")} of '
              f'{mission.summary.get("survivors_total", "-")} found, '
              f'{len(mission.false)} false standbys, {mission.wall_s:.0f} s wall '
              f'({time.monotonic() - start:.0f} s so far); logs in {run_dir}',
              file=sys.stderr, flush=True)
        if cache != shared:
            shutil.rmtree(cache, ignore_errors=True)
    claims.close()
    shutil.rmtree(shared, ignore_errors=True)  # the solved member values are large
    figures = summarise_live(building, missions, prepare_s, options.keep_tables)
    if options.repeat > 1:
        figures['repeated'] = repeated(missions)
    print(table(building, missions))
    team = LIVE_TEAMS[options.leader_policy]
    print(json.dumps({
        'bench': 'live', 'building': building.name, 'policy': team,
        'seeds': [seeds.start, seeds.stop - 1], 'timeout_s': options.timeout,
        'wall_s': round(time.monotonic() - start, 1), 'run_dir': str(run_root), **figures}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
