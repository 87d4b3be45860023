"""
System tests of the live benchmarks: ``bench.sh live`` (one real mission) and
``bench.sh leader-load`` (the leader with many fake members), run as a user runs them.
"""

from __future__ import annotations

import json
from pathlib import Path
import subprocess

from harness import SCRIPTS
import pytest

pytestmark = pytest.mark.system

MISSION_KEYS = {
    'missions', 'all_found_rate', 'all_found_ci95', 'survivors_found_mean',
    'survivors_found_ci95', 'time_to_all_s_median', 'robots_lost_mean', 'energy_used_mean',
    'orders_by_source', 'decision_us_p50', 'decision_us_p99', 'prepare_s'}
LIVE_KEYS = {'false_standbys', 'frame_to_move_ms_p50', 'frame_to_move_ms_p99'}


def last_json(output: str) -> dict[str, object]:
    """Return the JSON object on the output's last line."""
    value = json.loads(output.strip().splitlines()[-1])
    assert isinstance(value, dict)
    return value


def test_bench_live_runs_one_mission_and_reports_sane_figures(
        ros_domain: int, tmp_path: Path) -> None:
    done = subprocess.run(
        [str(SCRIPTS / 'bench.sh'), 'live', '--missions', '1', '--timeout', '60',
         '--domain', str(ros_domain), '--run-dir', str(tmp_path)],
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    figures = last_json(done.stdout)
    assert MISSION_KEYS | LIVE_KEYS <= figures.keys()
    assert figures['missions'] == 1 and figures['seeds'] == [0, 0]
    rate = figures['all_found_rate']
    low, high = figures['all_found_ci95']  # type: ignore[misc]
    assert rate in (0.0, 1.0) and low <= rate <= high
    assert 0 <= figures['survivors_found_mean'] <= 2  # type: ignore[operator]
    assert 0 <= figures['robots_lost_mean'] <= 3  # type: ignore[operator]
    assert 0 < figures['energy_used_mean'] <= 3  # type: ignore[operator]
    shares = figures['orders_by_source']
    assert isinstance(shares, dict) and shares.get('rule-initial', 0) > 0
    assert abs(sum(shares.values()) - 1.0) < 0.01
    assert figures['decision_us_p50'] is None and figures['decision_us_reason']
    assert isinstance(figures['false_standbys'], int) and figures['false_standbys'] >= 0
    p50, p99 = figures['frame_to_move_ms_p50'], figures['frame_to_move_ms_p99']
    assert isinstance(p50, float) and isinstance(p99, float)
    assert 0 < p50 <= p99 < 5000
    assert figures['frames_matched'] > 10  # type: ignore[operator]
    assert figures['prepare_s'] > 0  # type: ignore[operator]
    assert (tmp_path / 'seed0' / 'demo.out').is_file()
    assert not (tmp_path / 'cache').exists()  # the solved policies are removed


def test_leader_load_detects_stopped_members_inside_the_bound(ros_domain: int) -> None:
    # At 1x, not the demo's 2x: a timer callback the loaded CI machine runs 100 ms late is
    # 0.2 s of sim time at 2x, beyond what this test is about (the detector's logic under
    # many members); docs/results.md has the 2x figures.
    done = subprocess.run(
        [str(SCRIPTS / 'bench.sh'), 'leader-load', '--members', '20', '--duration', '15',
         '--stop', '2', '--real-time-factor', '1'], capture_output=True, text=True,
        timeout=180)
    figures = last_json(done.stdout)
    assert figures['members'] == 20 and figures['stopped'] == 2
    assert figures['detected'] == 2, figures
    assert figures['detection_latency_max_s'] <= figures['bound_s'], figures  # type: ignore
    assert figures['false_standbys'] == 0, figures
    assert 0 < figures['leader_cpu_fraction'] < 2  # type: ignore[operator]
    assert figures['heartbeats_sent'] > 20 * 15 / 0.5 * 0.9  # type: ignore[operator]
    assert done.returncode == 0


def test_a_team_too_large_for_the_leader_model_runs_live_under_the_frontier_leader(
        ros_domain: int, tmp_path: Path) -> None:
    # crowd.yaml: six robots, too many for the leader MDP even with robots alike; the
    # planned leader refuses it (test_inputs_system), the frontier leader leads it.
    crowd = SCRIPTS.parent / 'src' / 'hrl_search_core' / 'test' / 'buildings' / 'crowd.yaml'
    done = subprocess.run(
        [str(SCRIPTS / 'bench.sh'), 'live', '--missions', '1', '--timeout', '150',
         '--building', str(crowd), '--leader-policy', 'greedy', '--domain', str(ros_domain),
         '--run-dir', str(tmp_path)],
        capture_output=True, text=True, timeout=400)
    assert done.returncode == 0, done.stderr[-3000:]
    figures = last_json(done.stdout)
    assert figures['policy'] == 'greedy/proposed', 'named as its headless counterpart'
    assert figures['missions'] == 1 and figures['survivors_found_mean'] >= 1
    shares = figures['orders_by_source']
    assert isinstance(shares, dict) and shares.get('policy', 0) > 0, 'the leader led'
    leader_log = (tmp_path / 'seed0' / 'leader.log').read_text()
    assert 'leading 6 robots' in leader_log and 'greedy policy' in leader_log
    assert 'Traceback' not in leader_log
