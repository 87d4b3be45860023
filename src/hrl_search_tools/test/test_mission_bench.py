"""The bench's policies: mixed teams, too large teams reported, tables kept over missions."""

import json
from pathlib import Path

from hrl_search_core.building import load_building
from hrl_search_core.mission.runner import MissionConfig, MissionResult
from hrl_search_core.mission.team_policies import OverlayLearner
from hrl_search_tools import mission_bench, mission_run
from hrl_search_tools.mission import Interrupts
import numpy as np
import pytest

BUILDINGS = Path(__file__).parents[2] / 'hrl_search_core' / 'test' / 'buildings'
TOO_LARGE = [  # (file, its name, what the refusal says to do)
    ('crowd.yaml', 'crowd', 'policy:=greedy'),  # the leader's model, even robots alike
    ('big_rooms.yaml', 'big-rooms', 'split the partitions'),  # the member's model
]
DEMO_WAY_OUT = {'crowd': 'demo.sh --leader-policy greedy', 'big-rooms': 'split the partitions'}


@pytest.mark.parametrize('file, name, way_out', TOO_LARGE)
def test_a_policy_too_large_for_the_building_is_reported_not_run(
        file: str, name: str, way_out: str) -> None:
    building = load_building(BUILDINGS / file)
    figures = mission_bench.run(building, ['greedy', 'mdp'], range(2),
                                MissionConfig(time_limit_s=60.0), 1, None)
    assert list(figures) == ['greedy', 'mdp']
    assert figures['greedy']['missions'] == 2
    assert figures['mdp']['missions'] == 0
    refused = figures['mdp']['refused']
    assert isinstance(refused, str) and name in refused and way_out in refused
    assert 'mdp' in mission_bench.table(figures) and 'refused' in mission_bench.table(figures)
    json.dumps(figures)  # the JSON line can hold it


def test_a_team_too_large_for_the_leader_model_runs_its_members_under_the_frontier_leader(
) -> None:
    building = load_building(BUILDINGS / 'crowd.yaml')
    figures = mission_bench.run(building, ['greedy/mdp', 'mdp', 'mdp/greedy'], range(2),
                                MissionConfig(time_limit_s=60.0), 1, None)
    assert figures['greedy/mdp']['missions'] == 2
    for name, way_out in (('mdp', '--policy greedy/mdp '), ('mdp/greedy', '--policy greedy ')):
        refused = figures[name]['refused']
        assert figures[name]['missions'] == 0
        assert isinstance(refused, str) and way_out in refused and 'policy:=greedy' in refused


@pytest.mark.parametrize('file, name, way_out', TOO_LARGE)
def test_the_demo_refuses_the_building_in_one_line_before_solving(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], file: str, name: str,
        way_out: str) -> None:
    code = mission_run.main(['--building', str(BUILDINGS / file), '--cache-dir', str(tmp_path),
                             '--run-dir', str(tmp_path / 'run')], Interrupts())
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err[-1].startswith(f"demo: building '{name}'") and way_out in err[-1]
    assert DEMO_WAY_OUT[name] in err[-1], 'with the way out of the demo itself'
    assert not list(tmp_path.glob('*.npy')), 'nothing solved'


def test_the_bench_runs_a_mixed_team_beside_the_policies_and_refuses_a_bad_name(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    common = ['--missions', '3', '--jobs', '1', '--cache-dir', str(tmp_path),
              '--building', str(BUILDINGS / 'ell.yaml')]
    assert mission_bench.main([*common, '--policy', 'greedy', 'mdp/greedy']) == 0
    out = capsys.readouterr().out.strip().splitlines()
    figures = json.loads(out[-1])['policies']
    assert list(figures) == ['greedy', 'mdp/greedy']
    assert figures['mdp/greedy']['missions'] == 3
    assert figures['mdp/greedy']['orders_by_source'] != figures['greedy']['orders_by_source'], (
        "the mixed team's orders are its own leader's")
    assert any(line.startswith('mdp/greedy ') for line in out), 'a row in the table'
    with pytest.raises(SystemExit) as stop:
        mission_bench.main([*common, '--policy', 'mdp/best'])
    assert stop.value.code == 2 and 'LEADER/MEMBERS' in capsys.readouterr().err


def test_the_bench_sets_the_learning_members_exploration_and_reports_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    common = ['--missions', '3', '--jobs', '1', '--cache-dir', str(tmp_path),
              '--building', str(BUILDINGS / 'solo.yaml'), '--policy', 'greedy/proposed']
    figures = {}
    for epsilon in ('0', '1'):
        assert mission_bench.main([*common, '--member-epsilon', epsilon]) == 0
        line = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        assert line['member_epsilon'] == float(epsilon)
        figures[epsilon] = line['policies']['greedy/proposed']
    assert figures['0']['energy_used_mean'] != figures['1']['energy_used_mean'], (
        'a member that explores every move drives another way')
    with pytest.raises(SystemExit) as stop:
        mission_bench.main([*common, '--member-epsilon', '-0.1'])
    assert stop.value.code == 2 and '--member-epsilon' in capsys.readouterr().err


def test_the_bench_sets_the_learning_members_learning_rate_and_reports_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    hot = tmp_path / 'hot.yaml'
    hot.write_text(HOT)
    common = ['--missions', '20', '--jobs', '1', '--cache-dir', str(tmp_path),
              '--building', str(hot), '--policy', 'greedy/proposed', '--keep-tables']
    robot = load_building(hot).robots[0]
    for rate in ('0.1', '0.5'):
        assert mission_bench.main([*common, '--member-learning-rate', rate]) == 0
        line = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        assert line['member_learning_rate'] == float(rate)
        member = mission_bench._PREPARED['greedy/proposed'].make_member(
            robot, np.random.default_rng(0))
        assert isinstance(member.learner, OverlayLearner)
        assert member.learner.config.alpha == float(rate), 'the rate reaches the members'
    with pytest.raises(SystemExit) as stop:
        mission_bench.main([*common, '--member-learning-rate', '0'])
    assert stop.value.code == 2 and '--member-learning-rate' in capsys.readouterr().err


HOT = """
name: hot
grid: |
  1.1 1.2 1.3
  1.4 1.5 1.6
hazards: [[1, 2]]
survivors: [[1, 6]]
robots:
  - {name: member_1, start: [1, 1]}
fire_spread_per_step: 0.0
"""


def test_with_kept_tables_the_learning_team_learns_over_missions_and_reports_its_curve(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # One robot beside a fixed fire: the proposed member's first move from 1.1 is into it.
    hot = tmp_path / 'hot.yaml'
    hot.write_text(HOT)
    common = ['--missions', '20', '--jobs', '2', '--cache-dir', str(tmp_path),
              '--building', str(hot), '--policy', 'greedy/proposed', 'greedy']
    runs = {}
    for keep in ([], ['--keep-tables']):
        assert mission_bench.main([*common, *keep]) == 0
        line = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        assert line['keep_tables'] is bool(keep)
        runs[bool(keep)] = line['policies']
    fresh, kept = runs[False], runs[True]
    assert 'learning_curve' not in fresh['greedy/proposed']
    curve = kept['greedy/proposed']['learning_curve']
    assert [part['seeds'] for part in curve] == [[2 * k, 2 * k + 1] for k in range(10)]
    assert sum(part['robots_lost_mean'] * part['missions'] for part in curve) == pytest.approx(
        20 * kept['greedy/proposed']['robots_lost_mean'])
    # A member destroyed in the fire teaches its kept table; a fresh table forgets it.
    assert kept['greedy/proposed']['robots_lost_mean'] < fresh['greedy/proposed'][
        'robots_lost_mean']
    # The frontier members learn nothing: the same missions either way.
    outcomes = ('all_found_rate', 'survivors_found_mean', 'time_to_all_s_median',
                'robots_lost_mean', 'energy_used_mean', 'orders_by_source')
    assert [kept['greedy'][k] for k in outcomes] == [fresh['greedy'][k] for k in outcomes]


def test_a_learning_curve_splits_the_missions_in_seed_order() -> None:
    results = [MissionResult('p', seed, 1, survivors_found=seed % 2, robots_lost=seed // 5)
               for seed in (4, 0, 3, 1, 2, 5, 6)]
    curve = mission_bench.learning_curve(results, parts=3)
    assert [part['seeds'] for part in curve] == [[0, 1], [2, 4], [5, 6]]
    assert [part['missions'] for part in curve] == [2, 3, 2]
    assert [part['robots_lost_mean'] for part in curve] == [0.0, 0.0, 1.0]
    assert [len(mission_bench.learning_curve(results[:n])) for n in (1, 7)] == [1, 7]


def test_the_intervals_of_counts_stay_between_their_bounds() -> None:
    # One robot lost in 20 missions: the normal interval 0.05 +- 0.098 would reach below 0.
    rare = [MissionResult('p', seed, 2, survivors_found=2, robots_lost=int(seed == 0))
            for seed in range(20)]
    rare[1].survivors_found = 1
    figures = mission_bench.summarise(rare, 0.0)
    low, high = figures['robots_lost_ci95']  # type: ignore[misc]
    assert low == 0.0 and 0.1 < high < 0.2
    low, high = figures['survivors_found_ci95']  # type: ignore[misc]
    assert 1.8 < low < 1.95 and high == 2.0
    # Away from the bounds the interval is the normal one.
    even = [MissionResult('p', seed, 2, survivors_found=1 + seed % 2, robots_lost=1 + seed % 2)
            for seed in range(20)]
    low, high = mission_bench.summarise(even, 0.0)['robots_lost_ci95']  # type: ignore[misc]
    half = 1.96 * np.std([1, 2] * 10, ddof=1) / np.sqrt(20)
    assert (low, high) == (round(1.5 - half, 4), round(1.5 + half, 4))
