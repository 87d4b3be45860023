"""
Fixtures for the system tests: an isolated DDS domain per test, and node processes.

Every system test gets its own ROS_DOMAIN_ID and LOCALHOST discovery, so tests (and a demo
running beside them) never hear each other: the id is claimed with a lock held for the test's
life and skips ids another run, a benchmark or a running node of this machine holds
(:mod:`hrl_search_tools.domains`). Every process a test starts is stopped when the test
ends, SIGINT first, then SIGKILL.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parent / 'support'))

from harness import Processes  # noqa: E402, I100
from hrl_search_tools.domains import claim_domain  # noqa: E402, I100
import pytest  # noqa: E402, I100


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    """Give the test (and the processes it starts) a DDS domain of its own, held till its end."""
    with claim_domain() as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        yield domain


@pytest.fixture
def processes(ros_domain: int, tmp_path: Path) -> Iterator[Processes]:
    """Start processes in the test's domain; all are stopped when the test ends."""
    group = Processes(tmp_path)
    try:
        yield group
    finally:
        group.stop_all()
