"""
System test of ``scripts/bench.sh faults``: the short form, on every CI run.

One run each of a freeze and a restore-link (both in the bench's namespaced team; the
restore-link run with the leader and each member in a network namespace of its own, when
root and ip are here), a short fuzz phase and a short intruder phase, against the real
processes: the JSON line must show both faults detected within the heartbeat timeout plus
one period, the cut-off robot recovered, intact Q-tables, no false standby, no node that
died, the fuzz's messages dropped and nothing of the intruder's acted on, and the bench
must leave no network namespace behind.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import shutil
import subprocess

from harness import SCRIPTS
import pytest

pytestmark = pytest.mark.system
HEARTBEAT_TIMEOUT_S = 2.0
HEARTBEAT_PERIOD_S = 0.5
CLOCK_SKEW_S = 0.3  # the probe's /clock trails the sim's by a tick or two


def _namespaces() -> set[str]:
    if shutil.which('ip') is None:
        return set()
    listed = subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True).stdout
    return {line.split()[0] for line in listed.splitlines() if line.startswith('hrl-')}


def test_bench_faults_short_form_detects_freeze_and_cut_link(
        ros_domain: int, tmp_path: Path) -> None:
    before = _namespaces()
    command = [str(SCRIPTS / 'bench.sh'), 'faults', '--runs', '1', '--kinds', 'freeze',
               'restore-link', '--fault-free', '0', '--fuzz-s', '3', '--intruder-s', '3',
               '--leader-load-s', '0', '--run-timeout', '45', '--domains', str(ros_domain),
               '--out', str(tmp_path / 'runs')]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600,
                            env=dict(os.environ))
    assert result.returncode == 0, result.stderr[-4000:]
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    netns = os.geteuid() == 0 and shutil.which('ip') is not None
    assert set(figures['kinds']) == ({'freeze', 'restore-link'} if netns else {'freeze'})
    assert set(figures['unavailable_kinds']) == (set() if netns else {'restore-link'})
    assert _namespaces() <= before  # the bench removed the namespaces it made
    if netns:
        assert figures['kinds']['restore-link']['recovered'] == 1, result.stderr[-4000:]
    for kind, kind_figures in figures['kinds'].items():
        assert kind_figures['runs'] == 1 and kind_figures['namespaced_runs'] == 1
        assert kind_figures['detected'] == 1, (kind, result.stderr[-4000:])
        assert 0.0 < kind_figures['latency_max_s'] <= (
            HEARTBEAT_TIMEOUT_S + HEARTBEAT_PERIOD_S + CLOCK_SKEW_S), kind_figures
        assert kind_figures['qtables_intact'] == 1, (kind, result.stderr[-4000:])
    assert figures['false_standbys'] == 0, result.stderr[-4000:]
    assert figures['nodes_died'] == 0, result.stderr[-4000:]
    assert figures['heartbeat_gap_p99_s'] is not None
    assert figures['heartbeat_gap_p99_s'] < HEARTBEAT_TIMEOUT_S
    assert figures['bad_inputs_sent'] > 50
    assert figures['bad_inputs_dropped'] >= figures['bad_inputs_sent'] / 4, figures
    assert figures['intruder_sent'] > 100 and figures['intruder_accepted'] == 0, figures
    assert figures['intruder_control_taken'] is True, figures  # the count is not blind
