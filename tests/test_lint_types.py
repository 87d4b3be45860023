"""The typed code of every package passes mypy (there is no ament_mypy wheel)."""

import subprocess
import sys

from harness import ROOT
import pytest

PACKAGES = [
    'src/hrl_search_core/hrl_search_core',
    'src/hrl_search_ros/hrl_search_ros',
    'src/leader_node/leader_node',
    'src/member_node/member_node',
    'src/hrl_search_tools/hrl_search_tools',
    'sim/hrl_search_sim',
]


@pytest.mark.linter
def test_mypy() -> None:
    result = subprocess.run([sys.executable, '-m', 'mypy', *PACKAGES],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
