"""Generated buildings: valid files of the shape asked, repeatable; the bench's verdicts."""

import json
import math
from pathlib import Path
import random

from hrl_search_core.building import load_building, parse_building, shortest_paths
from hrl_search_tools import building_bench, mission_bench
from hrl_search_tools.building_gen import generate, Shape
import pytest


def test_a_generated_building_is_a_valid_file_of_the_shape_drawn_from() -> None:
    rng = random.Random(3)
    shape = Shape()
    partitions, sizes = set(), set()
    for k in range(40):
        building = parse_building(generate(rng, f'g{k}', shape))
        assert building.name == f'g{k}'
        partitions.add(building.n_partitions)
        for j in range(1, building.n_partitions + 1):
            sizes.add(building.partition_size(j))
        starts = [robot.start for robot in building.robots]
        assert len(building.robots) == shape.robots and len(set(starts)) == shape.robots
        assert not set(starts) & set(building.hazards), 'no robot starts in fire'
        assert not set(building.survivors) & (set(building.hazards) | set(starts)), (
            'a survivor neither burns nor is found at a start')
        assert len(building.survivors) == building.n_goals == shape.survivors
        assert shape.fires[0] <= len(building.hazards) <= shape.fires[1]
        uniform = 1.0 / len(building.cells)
        assert all(p == pytest.approx(uniform) for prior in building.goal_priors
                   for p in prior), 'the team knows how many survivors, not where'
        for start in starts:  # every block reached from every start
            reached = {start} | {block for block, _, _ in shortest_paths(building, start)}
            assert reached == set(building.cells)
    assert partitions == {3, 4}
    assert sizes == {3, 4, 5, 6}


def test_the_same_seed_draws_the_same_buildings_and_another_seed_others() -> None:
    def draw(seed: int) -> list[str]:
        rng = random.Random(seed)
        return [generate(rng, f'g{k}') for k in range(5)]

    assert draw(1) == draw(1)
    assert not set(draw(1)) & set(draw(2))


@pytest.mark.parametrize('fields, message', [
    ({'rows': (3, 2)}, 'rows'),
    ({'partitions': (1, 2)}, 'at least 2 partitions'),
    ({'robots': 3, 'partitions': (2, 2), 'blocks_per_partition': (3, 3)}, 'do not fit'),
    ({'extra_door_chance': 1.5}, 'probability'),
])
def test_a_shape_that_cannot_give_a_building_is_refused(fields: dict[str, object],
                                                        message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Shape(**fields)  # type: ignore[arg-type]


def _figures(lost: tuple[float, float], found: tuple[float, float]) -> dict[str, object]:
    return {'robots_lost_ci95': list(lost), 'all_found_ci95': list(found)}


def test_a_verdict_needs_intervals_apart() -> None:
    base = _figures((0.20, 0.30), (0.95, 0.99))
    figures = {'greedy': base,
               'fewer_lost': _figures((0.10, 0.19), (0.90, 0.96)),
               'more_lost_fewer_found': _figures((0.31, 0.40), (0.80, 0.94)),
               'overlapping': _figures((0.25, 0.35), (0.96, 1.0)),
               'refused': {'missions': 0, 'refused': 'too large'}}
    judged = building_bench.verdicts(figures, 'greedy')
    assert judged == {
        'fewer_lost': {'robots_lost': 'better', 'all_found': 'level'},
        'more_lost_fewer_found': {'robots_lost': 'worse', 'all_found': 'worse'},
        'overlapping': {'robots_lost': 'level', 'all_found': 'level'}}
    assert building_bench.verdicts({'greedy': {'missions': 0, 'refused': 'x'}}, 'greedy') == {}
    counts = building_bench.tally([judged, {'fewer_lost': {'robots_lost': 'level',
                                                           'all_found': 'better'}}])
    assert counts['fewer_lost'] == {'robots_lost': {'better': 1, 'level': 1, 'worse': 0},
                                    'all_found': {'better': 1, 'level': 1, 'worse': 0}}


def _run(lost: float, lost_half: float, found: float, found_half: float
         ) -> dict[str, object]:
    return {'robots_lost_mean': lost, 'robots_lost_ci95': [lost - lost_half, lost + lost_half],
            'all_found_rate': found, 'all_found_ci95': [found - found_half, found + found_half]}


def test_pooled_figures_count_each_building_once_and_leave_out_a_policy_refused_anywhere(
) -> None:
    per_building = [
        {'greedy': _run(0.4, 0.06, 0.98, 0.02), 'proposed': _run(0.2, 0.08, 1.0, 0.0)},
        {'greedy': _run(0.2, 0.08, 1.0, 0.0), 'proposed': _run(0.1, 0.06, 0.96, 0.02)},
        {'greedy': _run(0.6, 0.1, 0.9, 0.04), 'proposed': {'missions': 0, 'refused': 'x'}},
    ]
    over_all = building_bench.pooled(per_building[:2])
    assert over_all['greedy']['buildings'] == over_all['proposed']['buildings'] == 2
    assert over_all['greedy']['robots_lost_mean'] == pytest.approx(0.3)
    assert over_all['proposed']['robots_lost_mean'] == pytest.approx(0.15)
    assert over_all['proposed']['all_found_rate'] == pytest.approx(0.98)
    low, high = over_all['proposed']['robots_lost_ci95']  # type: ignore[misc]
    assert (high - low) / 2 == pytest.approx(0.05)  # sqrt(0.08^2 + 0.06^2) / 2
    assert building_bench.verdicts(over_all, 'greedy') == {
        'proposed': {'robots_lost': 'better', 'all_found': 'level'}}
    with_refusal = building_bench.pooled(per_building)
    assert list(with_refusal) == ['greedy'], 'refused on one building: out of the pool'
    assert with_refusal['greedy']['buildings'] == 3
    assert with_refusal['greedy']['robots_lost_mean'] == pytest.approx(0.4)
    assert building_bench.pooled([]) == {}
    cut = {'greedy': _run(0.02, 0.04, 1.0, 0.0)}
    cut['greedy']['robots_lost_ci95'] = [0.0, 0.06]  # 0.02 +- 0.04 as summarise cuts it
    rare = building_bench.pooled([{'greedy': _run(0.0, 0.0, 1.0, 0.0)}, cut])
    assert rare['greedy']['robots_lost_ci95'] == [0.0, 0.03], 'the uncut half; none below 0'
    assert rare['greedy']['all_found_ci95'] == [1.0, 1.0]
    certain = building_bench.pooled([{'greedy': _run(0.0, 0.0, 1.0, 0.01)}])
    assert certain['greedy']['all_found_ci95'] == [0.99, 1.0], 'a rate stays in [0, 1]'


def test_the_t_quantile_is_students() -> None:
    # Tables of the 97.5% point: 12.706, 4.303, 3.182, 2.776, 2.069 (23), 2.010 (49).
    for df, table, within in ((1, 12.706, 1e-3), (2, 4.303, 1e-3), (3, 3.182, 0.01),
                              (4, 2.776, 0.005), (23, 2.069, 1e-3), (49, 2.010, 1e-3)):
        assert building_bench.t_quantile_975(df) == pytest.approx(table, rel=within), df
    assert building_bench.t_quantile_975(10 ** 6) == pytest.approx(1.96, abs=1e-3)
    with pytest.raises(ValueError):
        building_bench.t_quantile_975(0)


def test_the_difference_across_buildings_is_judged_by_its_spread_over_them() -> None:
    # Proposed loses 0.1 fewer on two buildings and 0.3 more on a third: pooled over many
    # missions its mean is level or better, but over three buildings its sign is unknown.
    per_building = [
        {'greedy': _run(0.4, 0.01, 0.98, 0.01), 'proposed': _run(0.3, 0.01, 0.99, 0.01)},
        {'greedy': _run(0.5, 0.01, 0.97, 0.01), 'proposed': _run(0.4, 0.01, 0.98, 0.01)},
        {'greedy': _run(0.1, 0.01, 1.0, 0.0), 'proposed': _run(0.4, 0.01, 1.0, 0.0)},
    ]
    lost = building_bench.across(per_building, 'greedy')['proposed']['robots_lost']
    assert isinstance(lost, dict)
    assert lost['difference'] == pytest.approx(1 / 30, abs=1e-4)
    assert (lost['buildings_below'], lost['buildings_above']) == (2, 1)
    sd = math.sqrt(((-0.1 - 1 / 30) ** 2 * 2 + (0.3 - 1 / 30) ** 2) / 2)
    half = building_bench.t_quantile_975(2) * sd / math.sqrt(3)
    assert lost['ci95'] == [round(1 / 30 - half, 4), round(1 / 30 + half, 4)]
    assert building_bench.across_verdicts(building_bench.across(per_building, 'greedy')) == {
        'proposed': {'robots_lost': 'level', 'all_found': 'level'}}
    # The same gain on every building: better on both, whatever the missions.
    steady = [{'greedy': _run(0.4 + k / 10, 0.2, 0.9, 0.05),
               'proposed': _run(0.3 + k / 10 + k / 1000, 0.2, 0.95 + k / 1000, 0.05)}
              for k in range(4)]
    assert building_bench.across_verdicts(building_bench.across(steady, 'greedy')) == {
        'proposed': {'robots_lost': 'better', 'all_found': 'better'}}
    worse = [{'greedy': b['proposed'], 'proposed': b['greedy']} for b in steady]
    assert building_bench.across_verdicts(building_bench.across(worse, 'greedy')) == {
        'proposed': {'robots_lost': 'worse', 'all_found': 'worse'}}
    one = building_bench.across(per_building[:1], 'greedy')['proposed']['all_found']
    assert isinstance(one, dict) and one['ci95'] is None
    refused = [*per_building, {'greedy': _run(0.1, 0.01, 1.0, 0.0),
                               'proposed': {'missions': 0, 'refused': 'x'}}]
    assert building_bench.across(refused, 'greedy') == {}


def test_the_bench_writes_each_building_runs_it_and_judges_against_the_baseline(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / 'buildings'
    code = building_bench.main(['--buildings', '2', '--seed', '5', '--missions', '30',
                                '--policy', 'random', '--out', str(out),
                                '--cache-dir', str(tmp_path / 'cache')])
    assert code == 0
    lines = capsys.readouterr().out.strip().splitlines()
    report = json.loads(lines[-1])
    assert report['bench'] == 'buildings' and report['baseline'] == 'greedy'
    assert [b['name'] for b in report['per_building']] == ['gen5_00', 'gen5_01']
    for entry, line in zip(report['per_building'], lines):
        assert line.startswith(entry['name'])
        building = load_building(entry['file'])  # written whole, and valid
        assert building.name == entry['name']
        assert entry['partitions'] == building.n_partitions
        figures = entry['policies']
        assert list(figures) == ['greedy', 'random']
        assert figures['greedy']['missions'] == figures['random']['missions'] == 30
        assert entry['verdicts'] == building_bench.verdicts(figures, 'greedy')
        # Random moves into fire: never fewer robots lost than the frontier team.
        assert entry['verdicts']['random']['robots_lost'] in ('level', 'worse')
    assert lines[-3].startswith('pooled over 2 buildings')
    assert lines[-2].startswith('across 2 buildings, less greedy')
    difference = report['across']['random']['robots_lost']
    assert difference['difference'] == pytest.approx(sum(
        b['policies']['random']['robots_lost_mean'] - b['policies']['greedy']['robots_lost_mean']
        for b in report['per_building']) / 2, abs=1e-4)
    assert report['across_verdicts'] == building_bench.across_verdicts(report['across'])
    pooled = report['pooled']
    assert pooled['random']['robots_lost_mean'] == pytest.approx(sum(
        b['policies']['random']['robots_lost_mean'] for b in report['per_building']) / 2, abs=1e-4)
    assert report['pooled_verdicts'] == building_bench.verdicts(pooled, 'greedy')
    tally = report['verdicts']['random']['robots_lost']
    assert sum(tally.values()) == 2
    assert tally['worse'] >= 1, 'random loses more robots than greedy somewhere'
    # Each building can be run again on its own, with the same figures.
    first = report['per_building'][0]
    assert mission_bench.main(['--building', first['file'], '--missions', '30',
                               '--policy', 'greedy', 'random',
                               '--cache-dir', str(tmp_path / 'cache')]) == 0
    again = json.loads(capsys.readouterr().out.strip().splitlines()[-1])['policies']
    for policy in ('greedy', 'random'):
        for key in ('robots_lost_mean', 'all_found_rate', 'energy_used_mean'):
            assert again[policy][key] == first['policies'][policy][key]


def test_the_bench_draws_the_shape_asked_and_refuses_one_that_cannot_be(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / 'buildings'
    assert building_bench.main(['--buildings', '2', '--missions', '5', '--policy', 'random',
                                '--partitions', '2', '2', '--blocks', '4', '5',
                                '--robots', '2', '--survivors', '1', '--out', str(out),
                                '--cache-dir', str(tmp_path / 'cache')]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report['shape']['robots'] == 2 and report['shape']['partitions'] == [2, 2]
    for entry in report['per_building']:
        building = load_building(entry['file'])
        assert building.n_partitions == 2 and len(building.robots) == 2
        assert building.n_goals == len(building.survivors) == 1
        assert all(4 <= building.partition_size(j) <= 5 for j in (1, 2))
    with pytest.raises(SystemExit) as refused:
        building_bench.main(['--partitions', '5', '6', '--rows', '2', '2', '--columns', '4',
                             '4', '--out', str(out)])
    assert refused.value.code == 2
    assert 'do not fit on a grid of 2 x 4 cells' in capsys.readouterr().err


def test_a_larger_team_on_a_larger_grid_can_be_drawn() -> None:
    shape = Shape(rows=(4, 5), columns=(5, 7), partitions=(4, 5), robots=6)
    building = parse_building(generate(random.Random(0), 'big', shape))
    assert len(building.robots) == 6 and building.n_partitions in (4, 5)


def test_runs_of_other_seeds_are_judged_together_and_unlike_runs_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def bench(name: str, *extra: str) -> Path:
        assert building_bench.main(['--buildings', '2', '--missions', '20', '--policy', 'random',
                                    '--out', str(tmp_path / 'b'), *extra,
                                    '--cache-dir', str(tmp_path / 'cache')]) == 0
        saved = tmp_path / name
        saved.write_text(capsys.readouterr().out)
        return saved

    five, six = bench('five.txt', '--seed', '5'), bench('six.txt', '--seed', '6')
    drawn = bench('drawn.txt', '--seed', '7', '--draw')
    assert building_bench.main(['--combine', str(five), str(six)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    report = json.loads(lines[-1])
    runs = [json.loads(path.read_text().strip().splitlines()[-1]) for path in (five, six)]
    buildings = runs[0]['per_building'] + runs[1]['per_building']
    assert [b['name'] for b in report['per_building']] == [
        'gen5_00', 'gen5_01', 'gen6_00', 'gen6_01']
    assert report['buildings'] == 4 and report['truth'] == 'building file'
    assert [run['seed'] for run in report['combined']] == [5, 6]
    per_building = [b['policies'] for b in buildings]
    assert report['across'] == building_bench.across(per_building, 'greedy')
    assert report['pooled'] == building_bench.pooled(per_building)
    assert report['across_verdicts'] == building_bench.across_verdicts(report['across'])
    assert sum(report['verdicts']['random']['robots_lost'].values()) == 4
    assert lines[0].startswith('pooled over 4 buildings')
    assert lines[1].startswith('across 4 buildings, less greedy')
    # One run combined alone says what the run said.
    assert building_bench.main(['--combine', str(five)]) == 0
    alone = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in ('verdicts', 'pooled', 'pooled_verdicts', 'across', 'across_verdicts'):
        assert alone[key] == runs[0][key], key
    garbled = tmp_path / 'garbled.txt'
    garbled.write_text('gen5_00 | greedy lost 0.1\n')
    for files, reason in (([five, drawn], 'differ in truth'),
                          ([five, five], 'in more than one run: gen5_00, gen5_01'),
                          ([five, garbled], 'garbled.txt: no JSON line'),
                          ([tmp_path / 'none.txt'], 'none.txt: no JSON line')):
        with pytest.raises(SystemExit) as refused:
            building_bench.main(['--combine', *map(str, files)])
        assert refused.value.code == 2
        assert reason in capsys.readouterr().err
