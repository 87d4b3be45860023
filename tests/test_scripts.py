"""The shell scripts as a user meets them: --help, sourcing env.sh, DDS kept on the host."""

from __future__ import annotations

import os
import subprocess

from harness import ROOT, SCRIPTS
import pytest


def bash(command: str, **env: str) -> subprocess.CompletedProcess[str]:
    """Run ``command`` in a fresh bash at the repository root."""
    environment = {k: v for k, v in os.environ.items() if k != 'ROS_AUTOMATIC_DISCOVERY_RANGE'}
    environment.update(env)
    return subprocess.run(['bash', '-c', command], cwd=ROOT, env=environment,
                          capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize('script', ['run_node.sh', 'echo.sh', 'bench.sh', 'test.sh'])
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
