"""
The opt-in Fast DDS profile (``config/fastdds_udp_localhost.xml``): UDP on loopback, no
shared memory (docs/reliability.md, "A killed process can block a shared-memory writer").

With it, a sim process runs no shared-memory transport thread, and a second process on the
same domain still finds it and hears its clock (unicast discovery on 127.0.0.1).
"""

from __future__ import annotations

from pathlib import Path
import subprocess
import time

from harness import executable, Processes, ROOT, SCRIPTS
import pytest

pytestmark = pytest.mark.system
PROFILE = ROOT / 'config' / 'fastdds_udp_localhost.xml'


def transport_threads(pid: int) -> list[str]:
    """Return the names of a process's Fast DDS transport threads (``dds.udp/shm.*``)."""
    names = [(task / 'comm').read_text().strip() for task in Path(f'/proc/{pid}/task').iterdir()]
    return [name for name in names if name.startswith(('dds.udp', 'dds.shm'))]


def test_the_udp_profile_runs_without_shared_memory_and_still_discovers(
        processes: Processes, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SYSTEM_DEFAULT')
    monkeypatch.setenv('FASTRTPS_DEFAULT_PROFILES_FILE', str(PROFILE))
    sim = processes.start('sim', [executable('hrl_search_sim', 'sim')])
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and not transport_threads(sim.pid):
        time.sleep(0.5)
    threads = transport_threads(sim.pid)
    assert threads and all(name.startswith('dds.udp') for name in threads), threads
    heard = subprocess.run(
        [str(SCRIPTS / 'echo.sh'), '/clock', 'rosgraph_msgs/msg/Clock', '--once',
         '--timeout', '30'], capture_output=True, text=True, timeout=120)
    assert heard.returncode == 0 and 'sec:' in heard.stdout, heard.stdout + heard.stderr
    assert processes.stop(sim, timeout_s=30.0) == 0, processes.log(sim)
