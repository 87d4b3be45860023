"""
Fixtures for the system tests: an isolated DDS domain per test, and node processes.

Every system test gets its own ROS_DOMAIN_ID and LOCALHOST discovery, so tests (and a demo
running beside them) never hear each other; every process a test starts is stopped when the
test ends, SIGINT first, then SIGKILL.
"""

from __future__ import annotations

from collections.abc import Iterator
import itertools
import os
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parent / 'support'))

from harness import Processes  # noqa: E402, I100
import pytest  # noqa: E402, I100

_DOMAINS = itertools.count((os.getpid() % 40) * 2 + 10)


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """Give the test (and the processes it starts) a DDS domain of its own."""
    domain = next(_DOMAINS) % 100 + 1
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return domain


@pytest.fixture
def processes(ros_domain: int, tmp_path: Path) -> Iterator[Processes]:
    """Start processes in the test's domain; all are stopped when the test ends."""
    group = Processes(tmp_path)
    try:
        yield group
    finally:
        group.stop_all()
