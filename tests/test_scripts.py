"""The shell scripts as a user meets them: --help, sourcing env.sh, DDS kept on the host."""

from __future__ import annotations

from collections.abc import Callable
import os
from pathlib import Path
import signal
import subprocess
import time

from harness import executable, Processes, ROOT, SCRIPTS
import pytest


def bash(command: str, **env: str) -> subprocess.CompletedProcess[str]:
    """Run ``command`` in a fresh bash at the repository root."""
    environment = {k: v for k, v in os.environ.items() if k != 'ROS_AUTOMATIC_DISCOVERY_RANGE'}
    environment.update(env)
    return subprocess.run(['bash', '-c', command], cwd=ROOT, env=environment,
                          capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize('script', ['run_node.sh', 'echo.sh', 'bench.sh', 'test.sh', 'topic.sh',
                                    'call.sh', 'record.sh', 'inject_fault.sh'])
def test_help_is_the_usage_and_exit_code_0(script: str) -> None:
    result = subprocess.run([str(SCRIPTS / script), '--help'], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.strip().splitlines()
    assert f'scripts/{script}' in result.stdout and 'set -e' not in lines[-1], result.stdout


def test_sourcing_env_sh_leaves_the_users_shell_options_alone() -> None:
    result = bash('set +u; source scripts/lib/env.sh 2>/dev/null; echo "$-";'
                  ' echo "$ROS_AUTOMATIC_DISCOVERY_RANGE"; echo "${NOT_SET_ANYWHERE}ok"')
    assert result.returncode == 0, result.stderr
    flags, discovery, unset = result.stdout.split()
    assert 'u' not in flags and discovery == 'LOCALHOST' and unset == 'ok'
    strict = bash('set -u; source scripts/lib/env.sh 2>/dev/null; echo "$-"')
    assert 'u' in strict.stdout.strip()


def test_a_chosen_discovery_range_is_kept() -> None:
    result = bash('source scripts/lib/env.sh 2>/dev/null; echo "$ROS_AUTOMATIC_DISCOVERY_RANGE"',
                  ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET')
    assert result.stdout.strip() == 'SUBNET'


def process_state(pid: int) -> str:
    """Return the state letter of a process (R, S, T, ...) from /proc."""
    return Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]


def wait_until(condition: Callable[[], bool], timeout_s: float) -> bool:
    """Poll ``condition`` until it holds or the timeout passes."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.2)
    return condition()


@pytest.mark.system
def test_inject_fault_sh_signals_members_and_the_leader_and_calls_the_sim(
        processes: Processes, tmp_path: Path) -> None:
    sim = processes.start('sim', [executable('hrl_search_sim', 'sim')])
    member = processes.start('member', [
        executable('member_node', 'member'), '--ros-args', '-r', '__ns:=/member_1',
        '-p', f'qtable_dir:={tmp_path}'])
    leader = processes.start('leader', [executable('leader_node', 'leader')])

    def inject(robot: str, kind: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([str(SCRIPTS / 'inject_fault.sh'), robot, kind],
                              capture_output=True, text=True, timeout=120)

    assert wait_until(lambda: 'ready in block' in processes.log(member), 120.0)
    assert inject('member_1', 'freeze').returncode == 0
    assert wait_until(lambda: process_state(member.pid) == 'T', 5.0)
    assert inject('member_1', 'thaw').returncode == 0
    assert wait_until(lambda: process_state(member.pid) != 'T', 5.0)
    sensor = inject('member_1', 'sensor')
    assert sensor.returncode == 0 and 'injected into member_1' in sensor.stdout, sensor
    refused = inject('nobody', 'destroy')
    assert refused.returncode == 1 and 'no robot' in refused.stdout, refused
    assert inject('member_2', 'kill').returncode == 1  # no such process: said, not guessed
    assert inject('member_1', 'kill').returncode == 0
    assert member.wait(10) == -signal.SIGKILL
    assert inject('-', 'leader-kill').returncode == 0
    assert leader.wait(10) == -signal.SIGKILL
    assert sim.poll() is None
