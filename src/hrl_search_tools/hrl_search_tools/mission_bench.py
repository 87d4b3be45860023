"""
The mission benchmark: team policies on many headless missions, paired by seed.

    scripts/bench.sh mission [--missions N] [--building FILE] [--policy NAME ...] [--draw]
                              [--member-epsilon E] [--member-learning-rate A] [--keep-tables]

A NAME is a team policy (``random``, ``greedy``, ``mdp``, ``q_learning``, ``proposed``) or
``LEADER/MEMBERS``, one policy's leader with another's members (``proposed/greedy``), to
tell what the leader and what the members do to the figures on the same seeds.

Every policy runs the missions of seeds ``first_seed .. first_seed + N - 1``; a seed fixes
the world's fire (the fire's draws do not depend on what the robots do), the truth (the
building file's, or drawn per seed with ``--draw``), the sensor's and the robots' streams,
so the policies meet the same fires and survivors. Prints a table, progress on stderr,
and as its last line one JSON object (see :func:`summarise` for the fields). A policy that
cannot be built for the building (its exact leader MDP is above
``leader.MAX_LEADER_STATES``) runs no mission: its entry is ``{"missions": 0, "refused":
"<why, and the way out>"}`` and the other policies run. A team too large for the leader
MDP still runs its members' policy under the frontier leader, ``greedy/MEMBERS``, which
reads no leader table: the refusal says so.

With ``--keep-tables`` each robot of a learning team keeps its table from one mission to
the next (``team_policies.prepare``'s ``keep_tables``: learning over missions, as the live
team's cache keeps it, and ``scripts/bench.sh live --keep-tables``). Each policy's missions
then run in seed order, one after another in one worker (the policies side by side), and
each policy's figures add ``learning_curve``: the same figures for each tenth of its
missions, in order (:func:`learning_curve`).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
from pathlib import Path
import statistics
import sys
import time

from hrl_search_core.building import Building
from hrl_search_core.leader import LeaderModelTooLarge
from hrl_search_core.mdp import ModelTooLarge
from hrl_search_core.mission.runner import (
    bin_us, LATENCY_BINS, MissionConfig, MissionResult, run_mission)
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.mission.team_policies import (
    MEMBER_ALPHA, MEMBER_EPSILON, MIXED, POLICIES, prepare, split_policy, Tables, TeamPolicy)
from hrl_search_core.policy_cache import default_cache_dir
from hrl_search_tools.options import building_option
import numpy as np

CHUNK = 25
"""Missions per worker task."""
CURVE_PARTS = 10
"""Parts of a policy's missions in its learning curve (``--keep-tables``)."""

_PREPARED: dict[str, TeamPolicy] = {}
"""Prepared policies, set before the workers fork (they share the tables)."""
_JOB: tuple[Building, SensorModel, MissionConfig] | None = None


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Return the Wilson score interval of a binomial proportion (95% by default)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def _mean_ci(values: list[int], most: float = math.inf, z: float = 1.96
             ) -> tuple[float, list[float]]:
    """
    Return the mean of counts and its normal (95% by default) interval, kept in [0, most].

    The counts cannot go below 0 nor above ``most``, so neither can their mean: the normal
    interval of a mean near a bound (few missions, rare losses) is cut there.
    """
    mean = statistics.fmean(values)
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    half = z * sd / math.sqrt(len(values))
    return mean, [round(max(mean - half, 0.0), 4), round(min(mean + half, most), 4)]


def _percentile(histogram: np.ndarray, q: float) -> float | None:
    total = int(histogram.sum())
    if total == 0:
        return None
    index = int(np.searchsorted(np.cumsum(histogram), q * total))
    return round(bin_us(index), 1)


def summarise(results: list[MissionResult], prepare_s: float) -> dict[str, object]:
    """
    Return one policy's figures.

    ``all_found_ci95`` is the Wilson interval; ``survivors_found_ci95`` and
    ``robots_lost_ci95`` the normal intervals of the means, cut at 0 and at the survivors
    (:func:`_mean_ci`); ``time_to_all_s_median``
    over the missions that found all (sim seconds, None if none did);
    ``orders_by_source`` the share of orders per source (reason); decision times (leader
    decisions and member steps together, and each alone) are from histograms with bins
    about 5% wide.
    """
    n = len(results)
    found = [r.survivors_found for r in results]
    all_found = sum(r.all_found for r in results)
    mean, found_ci = _mean_ci(found, max((r.survivors_total for r in results), default=0))
    lost_mean, lost_ci = _mean_ci([r.robots_lost for r in results])
    times = [r.time_to_all_s for r in results if r.time_to_all_s is not None]
    orders: dict[str, int] = {}
    for r in results:
        for source, count in r.orders_by_source.items():
            orders[source] = orders.get(source, 0) + count
    total_orders = sum(orders.values()) or 1
    leader = np.sum([r.leader_us for r in results], axis=0) if results else np.zeros(
        LATENCY_BINS)
    member = np.sum([r.member_us for r in results], axis=0) if results else np.zeros(
        LATENCY_BINS)
    low, high = wilson(all_found, n)
    return {
        'missions': n,
        'all_found_rate': round(all_found / n, 4),
        'all_found_ci95': [round(low, 4), round(high, 4)],
        'survivors_found_mean': round(mean, 4),
        'survivors_found_ci95': found_ci,
        'time_to_all_s_median': statistics.median(times) if times else None,
        'robots_lost_mean': round(lost_mean, 4),
        'robots_lost_ci95': lost_ci,
        'energy_used_mean': round(statistics.fmean(r.energy_used for r in results), 4),
        'orders_by_source': {k: round(v / total_orders, 4) for k, v in sorted(orders.items())},
        'decision_us_p50': _percentile(leader + member, 0.5),
        'decision_us_p99': _percentile(leader + member, 0.99),
        'leader_us_p99': _percentile(leader, 0.99),
        'member_us_p99': _percentile(member, 0.99),
        'prepare_s': round(prepare_s, 2),
    }


def learning_curve(results: list[MissionResult], parts: int = CURVE_PARTS
                   ) -> list[dict[str, object]]:
    """
    Return the figures of each of ``parts`` consecutive runs of missions (in seed order).

    Each entry: ``seeds`` (first and last), ``missions``, ``all_found_rate`` with its
    Wilson ``all_found_ci95``, ``robots_lost_mean`` with ``robots_lost_ci95``. Fewer
    missions than parts give one entry per mission.
    """
    ordered = sorted(results, key=lambda r: r.seed)
    bounds = np.linspace(0, len(ordered), min(parts, len(ordered)) + 1).round().astype(int)
    curve: list[dict[str, object]] = []
    for start, stop in zip(bounds[:-1], bounds[1:]):
        part = ordered[start:stop]
        found = sum(r.all_found for r in part)
        low, high = wilson(found, len(part))
        lost, lost_ci = _mean_ci([r.robots_lost for r in part])
        curve.append({
            'seeds': [part[0].seed, part[-1].seed], 'missions': len(part),
            'all_found_rate': round(found / len(part), 4),
            'all_found_ci95': [round(low, 4), round(high, 4)],
            'robots_lost_mean': round(lost, 4),
            'robots_lost_ci95': lost_ci})
    return curve


def _run_chunk(task: tuple[str, list[int]]) -> tuple[str, list[MissionResult]]:
    name, seeds = task
    assert _JOB is not None
    building, sensor, config = _JOB
    policy = _PREPARED[name]
    results = []
    for done, seed in enumerate(seeds, 1):
        result = run_mission(building, seed, policy, sensor, config)
        result.events = []  # not needed here; keeps what the workers send back small
        results.append(result)
        if policy.keeps_tables and done % (4 * CHUNK) == 0 and done < len(seeds):
            print(f'{name}: {done}/{len(seeds)} missions', file=sys.stderr, flush=True)
    return name, results


def run(building: Building, names: list[str], seeds: range, config: MissionConfig,
        jobs: int, cache_dir: Path | None, member_epsilon: float = MEMBER_EPSILON,
        keep_tables: bool = False, member_learning_rate: float = MEMBER_ALPHA
        ) -> dict[str, dict[str, object]]:
    """
    Prepare every policy, run its missions on ``jobs`` processes, return the figures.

    :param member_epsilon: the learning members' exploration (``team_policies.prepare``).
    :param keep_tables: learning over missions (module docstring): each policy's missions
        in seed order in one worker, and a ``learning_curve`` in its figures.
    :param member_learning_rate: the learning members' alpha (``team_policies.prepare``).
    """
    global _JOB
    tables = Tables(building, cache_dir)
    prepare_s: dict[str, float] = {}
    refused: dict[str, dict[str, object]] = {}
    for name in names:
        start = time.perf_counter()
        try:
            _PREPARED[name] = prepare(name, tables, member_epsilon=member_epsilon,
                                      keep_tables=keep_tables,
                                      member_learning_rate=member_learning_rate)
        except ModelTooLarge as error:
            why = str(error)
            if isinstance(error, LeaderModelTooLarge):
                members = split_policy(name)[1]
                team = 'greedy' if members == 'greedy' else f'greedy{MIXED}{members}'
                why += (f'; here, --policy {team} runs the {members} members with the '
                        'frontier leader, which needs no leader MDP')
            refused[name] = {'missions': 0, 'refused': why}
            print(f'{name}: refused: {why}', file=sys.stderr, flush=True)
            continue
        prepare_s[name] = time.perf_counter() - start
        print(f'{name}: prepared in {prepare_s[name]:.1f} s', file=sys.stderr, flush=True)
    runnable = [name for name in names if name not in refused]
    _JOB = (building, SensorModel.load(), config)
    chunk = len(seeds) if keep_tables else CHUNK  # a kept table's missions run in order
    tasks = [(name, list(seeds[i:i + chunk])) for name in runnable
             for i in range(0, len(seeds), chunk)]
    done: dict[str, list[MissionResult]] = {name: [] for name in runnable}
    start = time.perf_counter()
    context = multiprocessing.get_context('fork')  # workers share the prepared tables
    with context.Pool(jobs) as pool:
        for name, results in pool.imap_unordered(_run_chunk, tasks):
            done[name].extend(results)
            count = sum(map(len, done.values()))
            print(f'{count}/{len(seeds) * len(runnable)} missions '
                  f'({time.perf_counter() - start:.0f} s)', file=sys.stderr, flush=True)
    figures: dict[str, dict[str, object]] = {}
    for name in names:
        if name in refused:
            figures[name] = refused[name]
            continue
        results = sorted(done[name], key=lambda r: r.seed)
        figures[name] = summarise(results, prepare_s[name])
        if keep_tables:
            figures[name]['learning_curve'] = learning_curve(results)
    return figures


def table(figures: dict[str, dict[str, object]]) -> str:
    """Return the figures as a plain-text table."""
    width = max([11, *map(len, figures)])
    lines = [f'{"policy":<{width}} {"all found":>9} {"95% CI":>15} {"found":>6} {"t_all s":>8} '
             f'{"lost":>5} {"energy":>7} {"p50 us":>7} {"p99 us":>7} {"prep s":>7}']
    for name, f in figures.items():
        if 'refused' in f:
            lines.append(f'{name:<{width}} refused: {f["refused"]}')
            continue
        ci = f['all_found_ci95']
        assert isinstance(ci, list)
        low, high = ci
        t = f['time_to_all_s_median']
        lines.append(
            f'{name:<{width}} {f["all_found_rate"]:>9.3f} {f"[{low:.3f}, {high:.3f}]":>15} '
            f'{f["survivors_found_mean"]:>6.2f} {"-" if t is None else f"{t:.1f}":>8} '
            f'{f["robots_lost_mean"]:>5.2f} {f["energy_used_mean"]:>7.3f} '
            f'{f["decision_us_p50"]!s:>7} {f["decision_us_p99"]!s:>7} {f["prepare_s"]:>7}')
    return '\n'.join(lines)


def policy_name(name: str) -> str:
    """Return ``name`` if it names a team (:func:`split_policy`); else an argparse error."""
    try:
        split_policy(name)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return name


def main(args: list[str] | None = None) -> int:
    """Run the benchmark; print the table and the JSON line."""
    parser = argparse.ArgumentParser(
        prog='bench.sh mission', description='Run headless missions of each team policy, '
        'paired by seed, and report how often the team finds every survivor.')
    parser.add_argument('--missions', type=int, default=1000, metavar='N',
                        help='missions per policy (default 1000)')
    parser.add_argument('--building', default='', metavar='FILE',
                        help='building YAML (default: the embedded paper building)')
    parser.add_argument('--policy', action='extend', nargs='+', type=policy_name,
                        metavar='NAME', help=f'team policies (default all: '
                                             f'{", ".join(POLICIES)}); LEADER/MEMBERS runs '
                                             "one policy's leader with another's members, "
                                             'e.g. proposed/greedy')
    parser.add_argument('--draw', action='store_true',
                        help='draw the initial fire and survivors per seed instead of taking '
                             'them from the building file')
    parser.add_argument('--first-seed', type=int, default=0, metavar='S',
                        help='seed of the first mission (default 0)')
    parser.add_argument('--jobs', type=int, default=2, metavar='J',
                        help='worker processes (default 2)')
    parser.add_argument('--time-limit', type=float, default=600.0, metavar='S',
                        help='give a mission up after S sim seconds (default 600)')
    parser.add_argument('--member-epsilon', type=float, default=MEMBER_EPSILON, metavar='E',
                        help='exploration of the learning members (q_learning, proposed) '
                             f"per move (default {MEMBER_EPSILON}, the member node's "
                             'epsilon); 0 keeps their online updates without exploring')
    parser.add_argument('--member-learning-rate', type=float, default=MEMBER_ALPHA,
                        metavar='A', help='learning rate (alpha) of the learning members '
                                          f"(default {MEMBER_ALPHA}, the member node's "
                                          'learning_rate)')
    parser.add_argument('--keep-tables', action='store_true',
                        help="keep each learning robot's table from one mission to the next "
                             '(learning over missions, as the live cache); missions then run '
                             'in seed order and each policy reports its learning curve')
    parser.add_argument('--cache-dir', default='', metavar='DIR',
                        help='policy cache (default: $XDG_CACHE_HOME/hrl_search)')
    options = parser.parse_args(sys.argv[1:] if args is None else args)
    if options.missions < 1 or options.jobs < 1:
        parser.error('--missions and --jobs must be at least 1')
    if not 0.0 <= options.member_epsilon <= 1.0:
        parser.error(f'--member-epsilon must be in [0, 1], got {options.member_epsilon}')
    if not 0.0 < options.member_learning_rate <= 1.0:
        parser.error('--member-learning-rate must be in (0, 1], got '
                     f'{options.member_learning_rate}')
    building = building_option(parser, options.building)
    names = options.policy or list(POLICIES)
    seeds = range(options.first_seed, options.first_seed + options.missions)
    config = MissionConfig(time_limit_s=options.time_limit, draw_truth=options.draw)
    start = time.perf_counter()
    figures = run(building, names, seeds, config, options.jobs,
                  Path(options.cache_dir) if options.cache_dir else default_cache_dir(),
                  options.member_epsilon, options.keep_tables, options.member_learning_rate)
    print(table(figures))
    print(json.dumps({
        'bench': 'mission', 'building': building.name, 'missions': options.missions,
        'seeds': [seeds.start, seeds.stop - 1],
        'truth': 'drawn per seed' if options.draw else 'building file',
        'time_limit_s': options.time_limit, 'member_epsilon': options.member_epsilon,
        'member_learning_rate': options.member_learning_rate,
        'keep_tables': options.keep_tables,
        'jobs': options.jobs,
        'wall_s': round(time.perf_counter() - start, 1), 'policies': figures}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
