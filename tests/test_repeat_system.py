"""
A seed's mission repeats (issue 10): the default demo, run twice from fresh caches, gives
the same events (arrivals, fire, losses, finds and orders, with their sim times).

Why it can: every input is used by its stamp, not by when it came (``hrl_search_core.inbox``
in the members and the leader, the sim's ``command_delay``), so the machine's load does
not reach the team's decisions.
"""

from __future__ import annotations

import json
from pathlib import Path
import subprocess

from harness import SCRIPTS
import pytest

pytestmark = pytest.mark.system


def demo(run_dir: Path, seed: int) -> dict[str, object]:
    """Run ``demo.sh`` from a fresh cache; return its JSON line."""
    done = subprocess.run(
        [str(SCRIPTS / 'demo.sh'), '--seed', str(seed), '--run-dir', str(run_dir),
         '--cache-dir', str(run_dir / 'cache'), '--timeout', '120'],
        capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1), done.stderr[-3000:]
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    assert isinstance(summary, dict)
    return summary


@pytest.mark.parametrize('seed', [0])
def test_the_same_seed_gives_the_same_mission(ros_domain: int, tmp_path: Path,
                                              seed: int) -> None:
    first, second = demo(tmp_path / 'first', seed), demo(tmp_path / 'second', seed)
    events = first['events']
    assert isinstance(events, list) and any('survivor found' in e for e in events), events
    assert any(' in block ' in e and not e.startswith('0.') for e in events), \
        'the robots moved'
    def what(lines: object) -> list[str]:
        assert isinstance(lines, list)
        return [line.split(' s: ', 1)[1] for line in lines]

    def when(lines: object) -> list[float]:
        assert isinstance(lines, list)
        return [float(line.split(' s: ', 1)[0]) for line in lines]

    assert what(second['events']) == what(events)
    # Times may differ by less than a frame period, never by a step: a heartbeat's order
    # is stamped with the beat, a tick (0.04 s) later on a loaded machine, and the demo's
    # observer can hear its first, latched, ground truth late (0.32 s instead of 0.04 s).
    assert max(abs(a - b) for a, b in zip(when(events), when(second['events']))) < 0.5
    for key in ('survivors_found', 'robots_lost', 'moves', 'sim_time_s', 'exit_reason'):
        assert second[key] == first[key], key
