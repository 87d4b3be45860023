"""
The mission runner behind ``scripts/demo.sh``: start the team, watch it, stop it, report.

Starts the leader and one member per robot of the building as separate processes (the
installed executables, exactly what ``ros2 run`` would exec), watches ``/leader/team_state``
until the timeout, stops every process it started (also on Ctrl-C) and prints a summary,
then one JSON object as the last line.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Any

from ament_index_python.packages import get_package_prefix
from hrl_search_core.building import Building, default_building_path, load_building
from hrl_search_msgs.msg import TeamState
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
STOP_GRACE_S = 10.0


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

    def start(self) -> None:
        """Start the process in its own session, so Ctrl-C reaches it only through us."""
        with open(self.log_path, 'wb') as log:
            self.process = subprocess.Popen(self.command, stdout=log, stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, start_new_session=True)

    def signal(self, signum: int) -> None:
        """Send a signal to the process group, if it still runs."""
        if self.process is not None and self.process.poll() is None:
            os.killpg(self.process.pid, signum)

    def stop(self) -> int | None:
        """Stop with SIGINT, then SIGKILL after a grace period; return the exit code."""
        if self.process is None:
            return None
        self.signal(signal.SIGINT)
        try:
            self.process.wait(STOP_GRACE_S)
        except subprocess.TimeoutExpired:
            self.signal(signal.SIGKILL)
            self.process.wait()
        return self.process.returncode


@dataclass
class Observer:
    """What the runner has seen of the team."""

    team_state: TeamState | None = None
    team_states: int = 0
    heard: set[str] = field(default_factory=set)

    def on_team_state(self, message: TeamState) -> None:
        """Keep the latest team state and who has been heard."""
        self.team_state = message
        self.team_states += 1
        self.heard.update(r.robot_name for r in message.robots if r.last_heard.sec or
                          r.last_heard.nanosec)


def team_processes(building: Building, building_file: str, log_dir: Path) -> list[TeamProcess]:
    """Return the leader and member processes for the building."""
    params = ['-p', f'building_file:={building_file}']
    processes = [TeamProcess('leader', [executable('leader_node', 'leader'), '--ros-args',
                                        *params], log_dir / 'leader.log')]
    for name in building.robot_names:
        processes.append(TeamProcess(
            name, [executable('member_node', 'member'), '--ros-args', '-r', f'__ns:=/{name}',
                   *params], log_dir / f'{name}.log'))
    return processes


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the demo's command line."""
    parser = argparse.ArgumentParser(
        prog='demo.sh', description='Run the hrl_search team on a building and report.')
    parser.add_argument('--building', default='', metavar='FILE',
                        help='building YAML (default: the embedded paper building)')
    parser.add_argument('--timeout', type=float, default=10.0, metavar='S',
                        help='stop after S seconds of wall time (default 10)')
    parser.add_argument('--log-dir', default='', metavar='DIR',
                        help='where node logs go (default: a new folder under runs/)')
    return parser.parse_args(argv)


def run(options: argparse.Namespace) -> dict[str, Any]:
    """Run one mission and return its summary."""
    building_file = str(Path(options.building).resolve() if options.building
                        else default_building_path())
    building = load_building(building_file)
    log_dir = Path(options.log_dir or Path('runs') / time.strftime('%Y%m%d-%H%M%S'))
    log_dir.mkdir(parents=True, exist_ok=True)
    processes = team_processes(building, building_file, log_dir)
    context = Context()
    rclpy.init(context=context)
    observer = Observer()
    node = Node('mission', context=context)
    node.create_subscription(TeamState, '/leader/team_state', observer.on_team_state, LATCHED)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    start = time.monotonic()
    exit_reason = 'timeout'
    try:
        for process in processes:
            process.start()
        while time.monotonic() - start < options.timeout:
            executor.spin_once(timeout_sec=0.1)
            if observer.heard >= set(building.robot_names):
                exit_reason = 'all robots heard'
                break
    except KeyboardInterrupt:
        exit_reason = 'interrupted'
    finally:
        codes = {process.name: process.stop() for process in processes}
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    return {
        'robots': building.robot_names,
        'robots_heard': sorted(observer.heard),
        'team_states': observer.team_states,
        'exit_codes': codes,
        'wall_time_s': round(time.monotonic() - start, 2),
        'exit_reason': exit_reason,
        'log_dir': str(log_dir),
    }


def main(args: list[str] | None = None) -> int:
    """Run the demo; return 0 if every robot was heard by the leader."""
    options = parse_args(sys.argv[1:] if args is None else args)
    summary = run(options)
    print(f'heard {len(summary["robots_heard"])} of {len(summary["robots"])} robots '
          f'through the leader in {summary["wall_time_s"]} s ({summary["exit_reason"]}); '
          f'logs in {summary["log_dir"]}')
    print(json.dumps(summary))
    return 0 if summary['robots_heard'] == sorted(summary['robots']) else 1
