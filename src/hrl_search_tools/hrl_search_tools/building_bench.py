"""
The benchmark of buildings never seen: the mission benchmark on generated buildings.

    scripts/bench.sh buildings [--buildings N] [--seed S] [--missions M] [--draw]
                               [--policy NAME ...] [--baseline NAME] [--out DIR]
                               [--rows L H] [--columns L H] [--partitions L H]
                               [--blocks L H] [--robots R] [--survivors K]
    scripts/bench.sh buildings --combine RUN.json ...

Draws N buildings from seed S (:mod:`.building_gen`; by default 3-4 partitions of 3-6 blocks
on a grid of 2-4 rows and 4-7 columns, four robots, two survivors, uniform goal priors; the
shape options draw larger teams and buildings), writes each to DIR (so any one can be run
again with ``scripts/bench.sh mission --building DIR/NAME.yaml``), and runs the mission
benchmark on each (:func:`hrl_search_tools.mission_bench.run`: M missions a policy, paired
by seed). Per building it prints each policy's robots lost and all-found rate and the
verdict against the baseline; its last line is one JSON object: per building its file, shape
and figures (those of ``bench.sh mission``), per policy the verdicts counted over the
buildings, the figures pooled over them (:func:`pooled`, each building counted once;
a policy refused anywhere is left out) with their verdict, and each policy's difference
from the baseline across the buildings as a sample of buildings (:func:`across`: the
paired differences' mean and Student t interval) with its verdict.

A verdict compares the 95% intervals of a policy and the baseline on one building:
``better`` or ``worse`` when they do not overlap, else ``level``; for robots lost (a
mean) and for all found (a rate). A policy refused on a building (its model too large)
has no verdict there. The pooled verdict is of the same kind, for these buildings' mean;
the verdict across the buildings asks whether the difference's interval over the
buildings excludes 0, and is the one that speaks of buildings not drawn (each building's
fire is one scenario; with few buildings the pooled interval is narrow and the spread
between buildings wide).

``--combine`` judges the buildings of several earlier runs as one sample: it reads each
run's JSON line (its saved output), checks that the runs agree on the truth, the baseline
and the policies and share no building, and prints the pooled and across lines and a JSON
line of the same keys for all their buildings together. Runs of other seeds are other
buildings, so a sample can grow run by run, each with a cache of its own buildings' tables
only (a building's leader tables take about 0.9 GB).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path
import random
import sys
import time
from typing import Any

from hrl_search_core.building import parse_building
from hrl_search_core.mission.runner import MissionConfig
from hrl_search_core.mission.team_policies import POLICIES
from hrl_search_core.policy_cache import default_cache_dir
from hrl_search_core.qtable_io import write_atomically
from hrl_search_tools.building_gen import generate, Shape
from hrl_search_tools.mission_bench import policy_name, run

DEFAULT_POLICIES = ('greedy', 'proposed')
"""The baseline and the default team; ``--policy`` runs others (each solves its tables)."""
VERDICTS = ('better', 'level', 'worse')


def verdict(figures: dict[str, object], baseline: dict[str, object], key: str,
            higher_is_better: bool) -> str:
    """
    Return ``better``, ``level`` or ``worse``: ``figures`` against ``baseline`` on ``key``.

    :param key: ``robots_lost`` or ``all_found``: the figures' ``<key>_ci95`` intervals.
    :param higher_is_better: True for all found, False for robots lost.
    """
    low, high = _interval(figures, key)
    base_low, base_high = _interval(baseline, key)
    if high < base_low:
        return 'worse' if higher_is_better else 'better'
    if low > base_high:
        return 'better' if higher_is_better else 'worse'
    return 'level'


def _interval(figures: dict[str, object], key: str) -> tuple[float, float]:
    interval = figures[f'{key}_ci95']
    assert isinstance(interval, list) and len(interval) == 2
    return float(interval[0]), float(interval[1])


def _half_width(figures: dict[str, object], key: str, ci_key: str) -> float:
    """
    Return the half width of one building's interval.

    A rate's Wilson interval taken as symmetric; a mean's normal interval is symmetric but
    cut at 0 (``mission_bench.summarise``), so its half is the upper side's.
    """
    low, high = _interval(figures, ci_key)
    if ci_key == 'all_found':
        return (high - low) / 2
    return high - _number(figures, key)


def _number(figures: dict[str, object], key: str) -> float:
    value = figures[key]
    assert isinstance(value, (int, float))
    return float(value)


def verdicts(figures: dict[str, dict[str, object]], baseline: str
             ) -> dict[str, dict[str, str]]:
    """Return each policy's verdicts against ``baseline`` on one building (none if refused)."""
    base = figures.get(baseline)
    if base is None or 'refused' in base:
        return {}
    return {name: {'robots_lost': verdict(f, base, 'robots_lost', False),
                   'all_found': verdict(f, base, 'all_found', True)}
            for name, f in figures.items() if name != baseline and 'refused' not in f}


def tally(per_building: list[dict[str, dict[str, str]]]) -> dict[str, dict[str, dict[str, int]]]:
    """Count each policy's verdicts over the buildings: policy -> figure -> verdict -> n."""
    counts: dict[str, dict[str, dict[str, int]]] = {}
    for building in per_building:
        for name, figures in building.items():
            for key, value in figures.items():
                row = counts.setdefault(name, {}).setdefault(key, dict.fromkeys(VERDICTS, 0))
                row[value] += 1
    return counts


def pooled(per_building: list[dict[str, dict[str, object]]]) -> dict[str, dict[str, object]]:
    """
    Return each policy's figures averaged over the buildings, each building counted once.

    ``robots_lost_mean`` and ``all_found_rate`` are the means of the buildings' own, and
    their ``_ci95`` the interval of a mean of independent estimates (half width
    ``sqrt(sum h_b^2) / n`` from each building's half width ``h_b``, :func:`_half_width`;
    both kept at or above 0, the rate's at or below 1). A
    policy refused on any building is left out, so every policy pooled is pooled over the
    same buildings.
    """
    if not per_building:
        return {}
    names = [name for name in per_building[0]
             if all('refused' not in figures[name] for figures in per_building)]
    n = len(per_building)
    out: dict[str, dict[str, object]] = {}
    for name in names:
        entry: dict[str, object] = {'buildings': n}
        for key, ci_key in (('robots_lost_mean', 'robots_lost'), ('all_found_rate', 'all_found')):
            mean = sum(_number(figures[name], key) for figures in per_building) / n
            half = math.sqrt(sum(_half_width(figures[name], key, ci_key) ** 2
                                 for figures in per_building)) / n
            low, high = max(mean - half, 0.0), mean + half
            if ci_key == 'all_found':  # a rate's interval stays in [0, 1]
                high = min(high, 1.0)
            entry[key] = round(mean, 4)
            entry[f'{ci_key}_ci95'] = [round(low, 4), round(high, 4)]
        out[name] = entry
    return out


def t_quantile_975(df: int) -> float:
    """
    Return the 97.5% quantile of Student's t with ``df`` degrees of freedom.

    Exact for 1 and 2; from 3 on the Cornish-Fisher expansion about the normal quantile,
    to four terms (within 1% at 3, within 0.02% from 20 on).
    """
    if df < 1:
        raise ValueError(f'degrees of freedom must be at least 1, got {df}')
    if df == 1:
        return math.tan(math.pi * 0.475)
    if df == 2:
        return 0.95 / math.sqrt(2 * 0.975 * 0.025)
    z = 1.959963984540054
    return (z + (z ** 3 + z) / (4 * df) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * df ** 2)
            + (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / (384 * df ** 3))


def across(per_building: list[dict[str, dict[str, object]]], baseline: str
           ) -> dict[str, dict[str, object]]:
    """
    Return each policy's difference from the baseline over the buildings, as a sample.

    The pooled interval (:func:`pooled`) is that of these buildings' mean: more missions
    narrow it however few the buildings. Whether a policy does better on buildings never
    seen asks about buildings drawn: per building, the policy's figure less the
    baseline's (paired: the same building and seeds), then the mean of those differences
    with its Student t 95% interval over the buildings, and how many buildings the
    difference goes each way. ``robots_lost`` and ``all_found`` entries: ``difference``,
    ``ci95``, ``buildings_below`` and ``buildings_above`` (differences below and above
    0). Policies refused anywhere are left out, as in :func:`pooled`; fewer than two
    buildings give no interval (None).
    """
    if not per_building or baseline not in per_building[0]:
        return {}
    names = [name for name in per_building[0] if name != baseline
             and all('refused' not in figures[name] and 'refused' not in figures[baseline]
                     for figures in per_building)]
    n = len(per_building)
    out: dict[str, dict[str, object]] = {}
    for name in names:
        entry: dict[str, object] = {'buildings': n}
        for key, label in (('robots_lost_mean', 'robots_lost'), ('all_found_rate', 'all_found')):
            diffs = [_number(figures[name], key) - _number(figures[baseline], key)
                     for figures in per_building]
            mean = sum(diffs) / n
            ci = None
            if n > 1:
                sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (n - 1))
                half = t_quantile_975(n - 1) * sd / math.sqrt(n)
                ci = [round(mean - half, 4), round(mean + half, 4)]
            entry[label] = {'difference': round(mean, 4), 'ci95': ci,
                            'buildings_below': sum(d < 0 for d in diffs),
                            'buildings_above': sum(d > 0 for d in diffs)}
        out[name] = entry
    return out


def across_verdicts(differences: dict[str, dict[str, object]]) -> dict[str, dict[str, str]]:
    """
    Return ``better``, ``level`` or ``worse`` per policy and figure from :func:`across`.

    ``better``/``worse`` when the interval of the difference excludes 0 (fewer robots lost,
    all found more often, is better); ``level`` otherwise, and without an interval.
    """
    judged: dict[str, dict[str, str]] = {}
    for name, entry in differences.items():
        judged[name] = {}
        for label, lower_is_better in (('robots_lost', True), ('all_found', False)):
            figures = entry[label]
            assert isinstance(figures, dict)
            ci = figures['ci95']
            if ci is None or ci[0] <= 0.0 <= ci[1]:
                judged[name][label] = 'level'
            else:
                judged[name][label] = 'better' if (ci[1] < 0.0) == lower_is_better else 'worse'
    return judged


def judge(buildings: list[dict[str, Any]], baseline: str) -> dict[str, Any]:
    """
    Return what is said of a set of buildings: verdicts counted, pooled, across.

    :param buildings: the JSON's ``per_building`` entries (``policies``, ``verdicts``).
    :param baseline: the policy the others are compared with.
    :return: the JSON's ``verdicts``, ``pooled``, ``pooled_verdicts``, ``across`` and
        ``across_verdicts``.
    """
    per_building = [entry['policies'] for entry in buildings]
    over_all = pooled(per_building)
    differences = across(per_building, baseline)
    return {'verdicts': tally([entry['verdicts'] for entry in buildings]),
            'pooled': over_all, 'pooled_verdicts': verdicts(over_all, baseline),
            'across': differences, 'across_verdicts': across_verdicts(differences)}


def _summary_lines(judged: dict[str, Any], baseline: str) -> list[str]:
    """Return the pooled line and the across line of :func:`judge`'s figures."""
    lines = []
    over_all, differences = judged['pooled'], judged['across']
    if over_all:
        count = next(iter(over_all.values()))['buildings']
        lines.append(_line(f'pooled over {count} buildings', over_all,
                           judged['pooled_verdicts']))
    if differences:
        lines.append(_across_line(baseline, differences, judged['across_verdicts']))
    return lines


def combine(parser: argparse.ArgumentParser, files: list[str]) -> int:
    """Judge the buildings of earlier runs (their saved outputs) as one sample."""
    runs = []
    for path in files:
        try:
            run_json = json.loads(Path(path).read_text(encoding='utf-8').strip().splitlines()[-1])
        except (OSError, IndexError, ValueError) as error:
            parser.error(f'--combine: {path}: no JSON line of bench.sh buildings ({error})')
        if not isinstance(run_json, dict) or run_json.get('bench') != 'buildings':
            parser.error(f'--combine: {path}: its last line is not the JSON of bench.sh buildings')
        runs.append(run_json)
    for key in ('truth', 'baseline'):
        values = sorted({str(run_json[key]) for run_json in runs})
        if len(values) > 1:
            parser.error(f'--combine: the runs differ in {key}: {values}')
    buildings = [entry for run_json in runs for entry in run_json['per_building']]
    policies = {tuple(entry['policies']) for entry in buildings}
    if len(policies) > 1:
        parser.error(f'--combine: the runs ran different policies: {sorted(policies)}')
    names = [entry['name'] for entry in buildings]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        parser.error(f'--combine: buildings in more than one run: {", ".join(twice)}')
    baseline = runs[0]['baseline']
    judged = judge(buildings, baseline)
    for line in _summary_lines(judged, baseline):
        print(line)
    print(json.dumps({
        'bench': 'buildings', 'buildings': len(buildings),
        'combined': [{'file': path, 'seed': run_json['seed'], 'buildings': run_json['buildings'],
                      'missions': run_json['missions']} for path, run_json in zip(files, runs)],
        'truth': runs[0]['truth'], 'baseline': baseline, **judged,
        'per_building': buildings}))
    return 0


def main(args: list[str] | None = None) -> int:
    """Run the benchmark; print a line per building and the JSON line."""
    parser = argparse.ArgumentParser(
        prog='bench.sh buildings', description='Draw buildings never seen and run the '
        'mission benchmark on each: how the team compares with the baseline there.')
    parser.add_argument('--buildings', type=int, default=12, metavar='N',
                        help='buildings to draw (default 12)')
    parser.add_argument('--seed', type=int, default=0, metavar='S',
                        help='seed the buildings are drawn from (default 0)')
    parser.add_argument('--missions', type=int, default=300, metavar='M',
                        help='missions per policy and building (default 300)')
    parser.add_argument('--draw', action='store_true',
                        help='draw the initial fire and survivors per mission instead of '
                             'taking those of the generated file')
    parser.add_argument('--policy', action='extend', nargs='+', type=policy_name,
                        metavar='NAME', help='team policies (default: '
                                             f'{" ".join(DEFAULT_POLICIES)}; any of '
                                             f'{", ".join(POLICIES)} or LEADER/MEMBERS)')
    parser.add_argument('--baseline', default='greedy', type=policy_name, metavar='NAME',
                        help='the policy the others are compared with (default greedy)')
    default = Shape()
    parser.add_argument('--rows', type=int, nargs=2, default=default.rows,
                        metavar=('LOW', 'HIGH'),
                        help=f'grid rows (default {default.rows[0]} {default.rows[1]})')
    parser.add_argument('--columns', type=int, nargs=2, default=default.columns,
                        metavar=('LOW', 'HIGH'),
                        help=f'grid columns (default {default.columns[0]} {default.columns[1]})')
    parser.add_argument('--partitions', type=int, nargs=2, default=default.partitions,
                        metavar=('LOW', 'HIGH'), help='partitions of a building (default '
                        f'{default.partitions[0]} {default.partitions[1]})')
    parser.add_argument('--blocks', type=int, nargs=2, default=default.blocks_per_partition,
                        metavar=('LOW', 'HIGH'), help='blocks of a partition (default '
                        f'{default.blocks_per_partition[0]} {default.blocks_per_partition[1]}; '
                        'above 6, member models of tens of millions of states)')
    parser.add_argument('--robots', type=int, default=default.robots, metavar='R',
                        help=f'robots of a building (default {default.robots})')
    parser.add_argument('--survivors', type=int, default=default.survivors, metavar='K',
                        help=f'survivors (goals) of a building (default {default.survivors})')
    parser.add_argument('--out', default='', metavar='DIR',
                        help='where the building files are written (default: '
                             '$XDG_CACHE_HOME/hrl_search/buildings)')
    parser.add_argument('--jobs', type=int, default=2, metavar='J',
                        help='worker processes (default 2)')
    parser.add_argument('--cache-dir', default='', metavar='DIR',
                        help='policy cache (default: $XDG_CACHE_HOME/hrl_search)')
    parser.add_argument('--combine', nargs='+', default=[], metavar='RUN',
                        help="judge the buildings of earlier runs' saved outputs as one "
                             'sample (no run; the other options are not used)')
    options = parser.parse_args(sys.argv[1:] if args is None else args)
    if options.combine:
        return combine(parser, options.combine)
    if options.buildings < 1 or options.missions < 1 or options.jobs < 1:
        parser.error('--buildings, --missions and --jobs must be at least 1')
    try:
        shape = Shape(rows=tuple(options.rows), columns=tuple(options.columns),
                      partitions=tuple(options.partitions),
                      blocks_per_partition=tuple(options.blocks), robots=options.robots,
                      survivors=options.survivors)
    except ValueError as error:
        parser.error(str(error))
    names = list(dict.fromkeys([options.baseline, *(options.policy or DEFAULT_POLICIES)]))
    cache_dir = Path(options.cache_dir) if options.cache_dir else default_cache_dir()
    out = Path(options.out) if options.out else default_cache_dir() / 'buildings'
    out.mkdir(parents=True, exist_ok=True)
    config = MissionConfig(draw_truth=options.draw)
    seeds = range(options.missions)
    rng = random.Random(options.seed)
    start = time.perf_counter()
    buildings: list[dict[str, Any]] = []
    for k in range(options.buildings):
        name = f'gen{options.seed}_{k:02d}'
        text = generate(rng, name, shape)
        path = out / f'{name}.yaml'
        write_atomically(path, lambda handle: handle.write(text.encode()))
        building = parse_building(text, str(path))
        print(f'{name}: {building.n_partitions} partitions, {len(building.cells)} blocks '
              f'({path})', file=sys.stderr, flush=True)
        figures = run(building, names, seeds, config, options.jobs, cache_dir)
        judged = verdicts(figures, options.baseline)
        buildings.append({'name': name, 'file': str(path),
                          'partitions': building.n_partitions, 'blocks': len(building.cells),
                          'policies': figures, 'verdicts': judged})
        print(_line(name, figures, judged), flush=True)
    judged_all = judge(buildings, options.baseline)
    for line in _summary_lines(judged_all, options.baseline):
        print(line, flush=True)
    print(json.dumps({
        'bench': 'buildings', 'seed': options.seed, 'buildings': options.buildings,
        'missions': options.missions, 'seeds': [0, options.missions - 1],
        'truth': 'drawn per seed' if options.draw else 'building file',
        'baseline': options.baseline, 'jobs': options.jobs,
        'shape': dataclasses.asdict(shape),
        'wall_s': round(time.perf_counter() - start, 1), **judged_all,
        'per_building': buildings}))
    return 0


def _line(label: str, figures: dict[str, dict[str, object]],
          judged: dict[str, dict[str, str]]) -> str:
    """Return one line: each policy's robots lost and all found, and its verdicts."""
    parts = [label]
    for policy, f in figures.items():
        if 'refused' in f:
            parts.append(f'{policy} refused')
            continue
        text = f'{policy} lost {f["robots_lost_mean"]:.3f} found {f["all_found_rate"]:.3f}'
        if policy in judged:
            text += f' ({judged[policy]["robots_lost"]}, {judged[policy]["all_found"]})'
        parts.append(text)
    return ' | '.join(parts)


def _across_line(baseline: str, differences: dict[str, dict[str, object]],
                 judged: dict[str, dict[str, str]]) -> str:
    """Return one line: each policy's differences from the baseline across the buildings."""
    count = next(iter(differences.values()))['buildings']
    parts = [f'across {count} buildings, less {baseline} (t 95%)']
    for policy, entry in differences.items():
        texts = []
        for label, word in (('robots_lost', 'lost'), ('all_found', 'found')):
            figures = entry[label]
            assert isinstance(figures, dict)
            ci = figures['ci95']
            interval = '' if ci is None else f' [{ci[0]:+.3f}, {ci[1]:+.3f}]'
            texts.append(f'{word} {figures["difference"]:+.3f}{interval} '
                         f'({judged[policy][label]})')
        parts.append(f'{policy} ' + ' '.join(texts))
    return ' | '.join(parts)


if __name__ == '__main__':
    sys.exit(main())
