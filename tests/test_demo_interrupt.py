"""
The demo under Ctrl-C: whenever and however often it is interrupted, it stops every process
it started and prints what it knows (summary and JSON), with no traceback (issue 12).
"""

from __future__ import annotations

import json
from pathlib import Path
import signal
import subprocess
import time

from harness import executable
import pytest

pytestmark = pytest.mark.system


def children_of(run_dir: Path) -> list[str]:
    """Return the command lines of node processes still running for this run (by cache dir)."""
    found = subprocess.run(['pgrep', '-af', str(run_dir / 'cache')], capture_output=True,
                           text=True, check=False).stdout.splitlines()
    return [line for line in found if 'pgrep' not in line]


def interrupted_demo(tmp_path: Path, at: list[float]) -> tuple[int, str, str]:
    """Run the demo, SIGINT it at these wall seconds from its start; return (rc, out, err)."""
    run_dir = tmp_path / 'run'
    out_path, err_path = tmp_path / 'demo.out', tmp_path / 'demo.err'
    with open(out_path, 'wb') as out, open(err_path, 'wb') as err:
        demo = subprocess.Popen([
            executable('hrl_search_tools', 'mission'), '--seed', '1', '--timeout', '60',
            '--run-dir', str(run_dir), '--cache-dir', str(run_dir / 'cache')],
            stdout=out, stderr=err, stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        start = time.monotonic()
        for moment in at:
            time.sleep(max(0.0, start + moment - time.monotonic()))
            if demo.poll() is None:
                demo.send_signal(signal.SIGINT)
        rc = demo.wait(60.0)
    finally:
        if demo.poll() is None:
            demo.kill()
            demo.wait()
    assert children_of(run_dir) == [], 'node processes left running'
    return (rc, out_path.read_text(encoding='utf-8', errors='replace'),
            err_path.read_text(encoding='utf-8', errors='replace'))


@pytest.mark.parametrize('at', [
    [1.0],                    # during the one-time solve (fresh cache)
    [1.0, 1.1, 1.2],          # the same, three times in quick succession
    [25.0],                   # during the mission
    [25.0, 25.5, 26.0, 27.0],  # and again during the shutdown
])
def test_an_interrupted_demo_stops_everything_and_reports(
        ros_domain: int, tmp_path: Path, at: list[float]) -> None:
    rc, out, err = interrupted_demo(tmp_path, at)
    assert 'Traceback' not in out + err, err
    summary = json.loads(out.strip().splitlines()[-1])
    assert summary['exit_reason'] in ('interrupted', 'all survivors found'), out
    assert rc == (0 if summary['exit_reason'] == 'all survivors found' else 1)
    assert 'orders_by_source' in summary and 'dropped_messages' in summary
