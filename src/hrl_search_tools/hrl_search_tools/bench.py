"""
Solver and learner benchmarks: ``python -m hrl_search_tools.bench solver``.

Prints one JSON object per line: per model and size ``model``, ``states``,
``actions``, ``transitions`` (nonzero successor entries (s, a, s') the model
implies; our solvers store none of them, only ``factor_entries`` table
entries), ``solver_s``, ``sweeps``, ``split_self_loops`` (whether the sweeps
were the split form, ``solvers.split_backup``), ``peak_mb``; for the leader at
the paper's size also ``pymdptoolbox_s``, ``ratio`` (theirs over ours) and
``policies_agree`` (both greedy policies with ties broken the same way,
``mdp.TIE_RTOL``; ``raw_policy_mismatches`` counts the states where
pymdptoolbox's own argmax differs, all of them ties), and the same for our
plain sweeps, the form pymdptoolbox's ValueIteration takes (``plain_solver_s``,
``plain_sweeps``, ``plain_ratio``, ``plain_policies_agree``); then Q-learning
throughput lines. Short cases run :data:`REPEATS` times and report the
fastest. Each case runs in its own subprocess so ``peak_mb`` (its
``ru_maxrss``) is that case's alone.
pymdptoolbox and scipy are benchmark-only dependencies
(``ros_ws/requirements-bench.txt``), imported only inside the benchmark case.
"""

from __future__ import annotations

from collections.abc import Callable
import copy
import inspect
import json
import resource
import subprocess
import sys
import time
from typing import Any

from hrl_search_core.leader import LeaderMDP
from hrl_search_core.mdp import greedy_actions, MDPModel, SparseTransitions
from hrl_search_core.solvers import DEFAULT_GAMMA, value_iteration
import numpy as np


LEADER_SIZES = [(3, 2, 2), (4, 2, 2), (3, 3, 2), (3, 3, 3), (4, 3, 2), (4, 3, 3), (4, 3, 4),
                (4, 3, 5), (4, 4, 2), (4, 3, 6)]
"""(p agents, r partitions, q goals) of the leader runs; (3, 2, 2) is the paper's."""
CASE_TIMEOUT_S = 600
REPEATS = 5
"""Runs of each short case (under a few seconds); the fastest is reported, as timeit does:
on a shared machine the others measure the neighbours too."""


def _fastest(run: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Return (fastest of ``repeats`` timed calls, in s; the last call's result)."""
    best, result = float('inf'), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return best, result


def _sizes(mdp: MDPModel[Any]) -> dict[str, int]:
    """Return a row's sizes; typed on the contract, so mypy checks that both models meet it."""
    return {'states': mdp.n_states, 'actions': mdp.n_actions}


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _leader_case(p: int, r: int, q: int, with_toolbox: bool) -> dict[str, Any]:
    mdp = LeaderMDP(p, r, q)
    # Counted first: its buffers are freed before the solve's, so peak_mb is the larger
    # of the two, not their sum.
    transitions = mdp.n_transitions()
    repeats = REPEATS if with_toolbox else 1
    solver_s, sol = _fastest(
        lambda: value_iteration(mdp, DEFAULT_GAMMA, tol=1e-6, with_q=False), repeats)
    row: dict[str, Any] = {
        'model': 'leader', 'size': {'agents': p, 'partitions': r, 'goals': q},
        **_sizes(mdp), 'transitions': transitions, 'factor_entries': mdp.n_factor_entries,
        'solver_s': round(solver_s, 4), 'sweeps': sol.sweeps, 'converged': sol.converged,
        'split_self_loops': sol.split_self_loops, 'runs': repeats}
    if with_toolbox:
        # The plain sweeps too, so the ratio of the sweep alone is on record.
        plain_s, plain = _fastest(
            lambda: value_iteration(mdp, DEFAULT_GAMMA, tol=1e-6, with_q=False,
                                    split_self_loops=False), repeats)
        row.update({'plain_solver_s': round(plain_s, 4), 'plain_sweeps': plain.sweeps})
        row.update(_toolbox(mdp, sol.policy, plain.policy, solver_s, plain_s))
    row['peak_mb'] = round(_peak_mb(), 1)
    return row


def _toolbox(mdp: LeaderMDP, policy: np.ndarray, plain_policy: np.ndarray, solver_s: float,
             plain_s: float) -> dict[str, Any]:
    import mdptoolbox.mdp
    import scipy.sparse

    n = mdp.n_states
    matrices = []
    for action in range(mdp.n_actions):
        src, dst, prob = mdp.transition_entries(action)
        matrices.append(scipy.sparse.csr_matrix((prob, (src, dst)), shape=(n, n)))
    reward = mdp.q_backup(np.zeros(n), 0.0)
    # pymdptoolbox stops when span(V_k+1 - V_k) < epsilon (1 - gamma) / gamma; this
    # epsilon makes that threshold our tol, 1e-6.
    epsilon = 1e-6 * DEFAULT_GAMMA / (1.0 - DEFAULT_GAMMA)
    options: dict[str, Any] = {'epsilon': epsilon, 'max_iter': 100_000}
    if 'skip_check' in inspect.signature(mdptoolbox.mdp.ValueIteration.__init__).parameters:
        options['skip_check'] = True
    else:
        # 4.0-b3 on PyPI has no skip_check (newer sources do); its input check densifies
        # the sparse matrices (minutes and 8 GB here), so it is skipped the same way.
        setattr(getattr(mdptoolbox.mdp, '_util'), 'check', lambda *args: None)
    # Only run() is timed: the constructor also bounds the number of iterations, a
    # Python loop over the states that takes longer than the solve. Each run gets a
    # fresh copy, as run() leaves its result in the object.
    prepared = mdptoolbox.mdp.ValueIteration(matrices, reward, DEFAULT_GAMMA, **options)
    theirs_s = float('inf')
    for _ in range(REPEATS):
        vi = copy.deepcopy(prepared)
        start = time.perf_counter()
        vi.run()
        theirs_s = min(theirs_s, time.perf_counter() - start)
    raw = np.asarray(vi.policy, dtype=np.int64)
    # Their greedy policy under our tie rule, from their values and their own matrices.
    their_v = np.asarray(vi.V, dtype=np.float64)
    their_q = np.stack([reward[:, a] + DEFAULT_GAMMA * (matrices[a] @ their_v)
                        for a in range(mdp.n_actions)], axis=1)
    theirs = greedy_actions(their_q)
    rows = np.flatnonzero(raw != policy)
    gap = np.abs(their_q[rows, policy[rows]] - their_q[rows, raw[rows]])
    return {'pymdptoolbox_s': round(theirs_s, 4), 'pymdptoolbox_sweeps': int(vi.iter),
            'ratio': round(theirs_s / solver_s, 2),
            'plain_ratio': round(theirs_s / plain_s, 2),
            'policies_agree': bool(np.array_equal(theirs, policy)),
            'policy_mismatches': int((theirs != policy).sum()),
            'plain_policies_agree': bool(np.array_equal(theirs, plain_policy)),
            'raw_policy_mismatches': int(rows.size),
            'raw_mismatch_max_q_gap': float(gap.max()) if gap.size else 0.0}


def _member_case() -> dict[str, Any]:
    from hrl_search_core.building import load_building
    from hrl_search_core.member import MemberMDP

    mdp = MemberMDP(load_building())
    start = time.perf_counter()
    sol = value_iteration(mdp, DEFAULT_GAMMA, tol=1e-6, with_q=False)
    solver_s = time.perf_counter() - start
    transitions = mdp.n_transitions() if isinstance(mdp, SparseTransitions) else None
    return {'model': 'member', 'size': {'building': 'paper-fig3'}, **_sizes(mdp),
            'transitions': transitions,
            'solver_s': round(solver_s, 4), 'sweeps': sol.sweeps,
            'converged': sol.converged, 'split_self_loops': sol.split_self_loops,
            'peak_mb': round(_peak_mb(), 1)}


def _learner_case() -> list[dict[str, Any]]:
    from hrl_search_core.learners import EpsilonSchedule, LearnerConfig, QLearner, train_batch

    mdp = LeaderMDP(3, 2, 2)
    rows = []
    for rule in ('eq7', 'eq8'):
        config = LearnerConfig(rule=rule, epsilon=EpsilonSchedule(1.0, 0.1, 20))
        values = np.zeros(mdp.n_states)
        n_envs, n_steps = 100_000, 50
        times = []
        for _ in range(REPEATS):
            start = time.perf_counter()
            result = train_batch(mdp, config, n_envs=n_envs, n_steps=n_steps,
                                 rng=np.random.default_rng(0), values=values)
            times.append(time.perf_counter() - start)
        rows.append({'model': 'leader', 'learner': f'batch_{rule}', 'states': mdp.n_states,
                     'actions': mdp.n_actions, 'n_envs': n_envs,
                     'updates': result.updates, 'runs': REPEATS,
                     'updates_per_s': round(result.updates / min(times)),
                     'updates_per_s_median': round(result.updates / float(np.median(times))),
                     'peak_mb': round(_peak_mb(), 1)})
    learner = QLearner(mdp.n_states, mdp.n_actions)
    rng = np.random.default_rng(0)
    n = 200_000
    s_arr = rng.integers(0, mdp.n_states, n)
    a_arr = rng.integers(0, mdp.n_actions, n)
    s_list, a_list = s_arr.tolist(), a_arr.tolist()
    start = time.perf_counter()
    for k in range(n - 1):
        learner.update(s_list[k], a_list[k], 1.0, s_list[k + 1])
    update_us = (time.perf_counter() - start) / (n - 1) * 1e6
    start = time.perf_counter()
    for k in range(n):
        learner.act(s_list[k], rng)
    act_us = (time.perf_counter() - start) / n * 1e6
    rows.append({'model': 'leader', 'learner': 'per_step_eq7', 'states': mdp.n_states,
                 'actions': mdp.n_actions, 'us_per_update': round(update_us, 2),
                 'us_per_act': round(act_us, 2), 'peak_mb': round(_peak_mb(), 1)})
    return rows


def _run_case(args: list[str]) -> None:
    kind = args[0]
    if kind == 'leader':
        p, r, q, toolbox = (int(x) for x in args[1:5])
        print(json.dumps(_leader_case(p, r, q, bool(toolbox))))
    elif kind == 'member':
        print(json.dumps(_member_case()))
    elif kind == 'learner':
        for row in _learner_case():
            print(json.dumps(row))
    else:
        raise SystemExit(f'unknown case {kind!r}')


def _subprocess(args: list[str]) -> None:
    cmd = [sys.executable, '-m', 'hrl_search_tools.bench', '_case', *args]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=CASE_TIMEOUT_S,
                              check=False)
    except subprocess.TimeoutExpired:
        print(json.dumps({'case': args, 'error': f'timeout after {CASE_TIMEOUT_S} s'}),
              flush=True)
        return
    if done.returncode != 0:
        tail = done.stderr.strip().splitlines()[-1:] or ['']
        print(json.dumps({'case': args, 'error': f'exit {done.returncode}: {tail[0]}'}),
              flush=True)
        return
    sys.stdout.write(done.stdout)
    sys.stdout.flush()


def main(argv: list[str] | None = None) -> int:
    """
    Run a benchmark and print JSON lines.

    ``solver`` runs the leader sizes (the paper's with pymdptoolbox), the member
    MDP of the paper's building and the Q-learning throughput cases; ``solver
    --quick`` runs only the paper-size leader and the learners.

    :param argv: command-line arguments.
    :return: exit status.
    """
    args = sys.argv[1:] if argv is None else argv
    if args and args[0] == '_case':
        _run_case(args[1:])
        return 0
    if not args or args[0] != 'solver':
        print('usage: python -m hrl_search_tools.bench solver [--quick]', file=sys.stderr)
        return 2
    quick = '--quick' in args[1:]
    sizes = LEADER_SIZES[:1] if quick else LEADER_SIZES
    for p, r, q in sizes:
        _subprocess(['leader', str(p), str(r), str(q), str(int((p, r, q) == (3, 2, 2)))])
    if not quick:
        _subprocess(['member'])
    _subprocess(['learner'])
    return 0


if __name__ == '__main__':
    sys.exit(main())
