"""
System test of ``scripts/bench.sh faults``: the short form, on every CI run.

One run each of a kill and a freeze (both in the bench's namespaced team), and a short
fuzz phase, against the real processes: the JSON line must show both faults detected
within the heartbeat timeout plus one period, intact Q-tables, no false standby and no
node that died.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import subprocess

from harness import SCRIPTS
import pytest

pytestmark = pytest.mark.system
HEARTBEAT_TIMEOUT_S = 2.0
HEARTBEAT_PERIOD_S = 0.5
CLOCK_SKEW_S = 0.3  # the probe's /clock trails the sim's by a tick or two


def test_bench_faults_short_form_detects_kill_and_freeze(
        ros_domain: int, tmp_path: Path) -> None:
    command = [str(SCRIPTS / 'bench.sh'), 'faults', '--runs', '1', '--kinds', 'kill',
               'freeze', '--fault-free', '0', '--fuzz-s', '4', '--leader-load-s', '0', '--run-timeout', '45',
               '--domains', str(ros_domain), '--out', str(tmp_path / 'runs')]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600,
                            env=dict(os.environ))
    assert result.returncode == 0, result.stderr[-4000:]
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(figures['kinds']) == {'kill', 'freeze'}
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
    assert figures['bad_inputs_sent'] > 100
    assert figures['bad_inputs_dropped'] >= figures['bad_inputs_sent'] / 4, figures
