"""
How long a member's Q-table save blocks the node, and how much it writes: JSON lines.

Builds the real member table of a building (4.4 M x 5 float64 for the paper's, from the
member MDP solution in the cache), then times each way of saving it while a ticker thread,
standing in for the heartbeat, wakes every 10 ms and records its longest wait:

- ``full``: what members did before the delta store: copy the whole table on the node's
  thread, then ``numpy.savez_compressed`` it in a thread of the same process;
- ``delta``: :class:`member_node.qtable_store.QTableStore`: copy the changed rows on the
  node's thread, write them (atomic, fsynced) in a thread.

Each line: ``mode``, ``changed_rows``, ``blocked_ms`` (the caller's thread), ``write_s``
(until the file is on disk), ``bytes`` written, ``ticker_max_gap_ms``.
Run: ``scripts/run_node.sh hrl_search_tools qtable_save_bench [--rows N ...]``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import tempfile
import threading
import time

from hrl_search_core.learners import LearnerConfig
from hrl_search_core.member import MemberMDP
from hrl_search_core.policy_cache import default_cache_dir, member_values
from hrl_search_core.qtable_io import save_qtable
from hrl_search_tools.options import building_option
from member_node.qtable_store import JournaledQLearner, QTableStore
import numpy as np
from numpy.typing import NDArray

GAMMA = 0.9
TICK_S = 0.01


class Ticker:
    """A thread that sleeps TICK_S in a loop and records its longest wake-up interval."""

    def __init__(self) -> None:
        """Start ticking."""
        self.max_gap_s = 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        last = time.perf_counter()
        while not self._stop.wait(TICK_S):
            now = time.perf_counter()
            self.max_gap_s = max(self.max_gap_s, now - last)
            last = now

    def stop(self) -> float:
        """Stop; return the longest interval beyond one tick [s]."""
        self._stop.set()
        self._thread.join()
        return max(0.0, self.max_gap_s - TICK_S)


def bench_full(q: NDArray[np.float64], folder: Path) -> dict[str, object]:
    """Time the old save: copy the whole table, compress it in a thread."""
    path = folder / 'full.npz'
    ticker = Ticker()
    start = time.perf_counter()
    snapshot = q.copy()
    writer = threading.Thread(target=save_qtable, args=(path, snapshot, 'member'))
    writer.start()
    blocked = time.perf_counter() - start
    writer.join()
    written = time.perf_counter() - start
    gap = ticker.stop()
    return {'mode': 'full', 'changed_rows': int(q.shape[0]), 'blocked_ms': blocked * 1e3,
            'write_s': written, 'bytes': path.stat().st_size, 'ticker_max_gap_ms': gap * 1e3}


def bench_delta(q: NDArray[np.float64], values: NDArray[np.float64], rows: int,
                folder: Path, rng: np.random.Generator) -> dict[str, object]:
    """Time the delta store with ``rows`` changed rows."""
    sizes = {'n_states': int(q.shape[0]), 'n_actions': int(q.shape[1])}
    store = QTableStore(folder / f'delta-{rows}.npz', 'member', values, GAMMA, sizes, {})
    learner = JournaledQLearner(sizes['n_states'], sizes['n_actions'],
                                LearnerConfig(gamma=GAMMA), q_init=q, values=values)
    for s in rng.choice(sizes['n_states'], size=rows, replace=False):
        learner.update(int(s), int(rng.integers(sizes['n_actions'])), 1.0, int(s))
    ticker = Ticker()
    start = time.perf_counter()
    store.save(learner)
    blocked = time.perf_counter() - start
    store.save(learner, wait=True)  # waits for the first write, then writes once more
    written = time.perf_counter() - start
    gap = ticker.stop()
    return {'mode': 'delta', 'changed_rows': rows, 'blocked_ms': blocked * 1e3,
            'write_s': written / 2, 'bytes': store.path.stat().st_size,
            'ticker_max_gap_ms': gap * 1e3}


def main(args: list[str] | None = None) -> None:
    """Print one JSON line per measured save."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rows', type=int, nargs='+', default=[300, 20_000],
                        help='changed rows of the delta saves (default: a mission, and many)')
    parser.add_argument('--no-full', action='store_true', help='skip the old full save')
    parser.add_argument('--building', default='', help='building file; default: the paper')
    options = parser.parse_args(args)
    mdp = MemberMDP(building_option(parser, options.building))
    values, _ = member_values(mdp, GAMMA, cache_dir=default_cache_dir())
    q = np.ascontiguousarray(mdp.q_backup(values, GAMMA))
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as folder:
        for rows in options.rows:
            print(json.dumps(bench_delta(q, values, rows, Path(folder), rng)), flush=True)
        if not options.no_full:
            print(json.dumps(bench_full(q, Path(folder))), flush=True)
