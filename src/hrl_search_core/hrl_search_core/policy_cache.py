"""
Solve a model once, keep the answer on disk: the policies the nodes start from.

A member starts its Q-table from the member MDP's value-iteration solution (a few seconds
for the paper's building); the leader starts from the leader MDP's solution or a Q-table
trained on it. Each is cached under a key made from the building, the model parameters and
the solver settings, so only the first run on a machine pays, and a change of any of them
solves again. Files are written atomically: a crash leaves the old file or none.
"""

from __future__ import annotations

from collections.abc import Callable
import hashlib
import os
from pathlib import Path
import tempfile
import weakref

from hrl_search_core.building import Building
from hrl_search_core.goal_belief import GoalBelief
from hrl_search_core.leader import LeaderTables, LumpedLeaderMDP
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.learners import EpsilonSchedule, LearnerConfig, train_batch
from hrl_search_core.member import MemberMDP
from hrl_search_core.solvers import DEFAULT_GAMMA, Solution, value_iteration
from hrl_search_core.transit import TransitRisk
import numpy as np
from numpy.typing import NDArray

CACHE_REVISION = 3
"""Part of every key; raised when the code computes a different table from the same settings
(2: the leader's sampler draws 32-bit uniforms, and greedy ties go to the lowest action;
3: value iteration splits self-loops, so the leader's and member's values are closer to
V*)."""
LEADER_POLICIES = ('q_learning', 'mdp')
"""Leader policy kinds: eq. (8) Q-learning trained on the leader MDP, or its VI solution."""
LEADER_TRAINING_STEPS = 4_000
"""Batch steps of the leader's eq. (8) training (times ``LEADER_TRAINING_ENVS`` updates)."""
LEADER_TRAINING_ENVS = 4_096
LEADER_LEARNING_RATE = 0.02
"""
Learning rate of the leader's training.

Eq. (8) bootstraps on the MDP's V, so its fixed point is the MDP's Q; a constant rate
leaves noise of order alpha in Q that breaks near-ties at random. At 0.1 the greedy
policy matches the MDP's in 62% of the paper-size states, at 0.02 (16 million updates,
about 3 s) in 74%; the rest are mostly exact or near ties.
"""


def default_cache_dir() -> Path:
    """Return ``$XDG_CACHE_HOME/hrl_search`` (default ``~/.cache/hrl_search``)."""
    base = os.environ.get('XDG_CACHE_HOME') or str(Path.home() / '.cache')
    return Path(base) / 'hrl_search'


def building_key(building: Building) -> tuple[object, ...]:
    """Return what of a building shapes its models: what the team knows, never the truth."""
    return (sorted(building.cells.items()), sorted(tuple(sorted(d)) for d in building.doors),
            building.goal_priors, len(building.robots))


def _key(*parts: object) -> str:
    return hashlib.sha256(repr((CACHE_REVISION, *parts)).encode()).hexdigest()[:16]


def cached_array(path: Path | None, compute: Callable[[], NDArray[np.float64]],
                 shape: tuple[int, ...]) -> tuple[NDArray[np.float64], bool]:
    """
    Return the array stored at ``path``, or compute, store and return it.

    :param path: cache file (``.npy``); None computes without caching.
    :param compute: makes the array when the cache has none of the right shape.
    :param shape: the shape a cached array must have to be used.
    :return: (the array, True if it was computed now).
    """
    if path is not None and path.is_file():
        try:
            array = np.load(path, allow_pickle=False)
        except (OSError, ValueError):
            array = None
        if array is not None and array.shape == shape:
            return array, False
    array = compute()
    if path is not None:
        _store(path, array)
    return array, True


def _store(path: Path, array: NDArray[np.float64]) -> None:
    """Write an array to ``path`` atomically."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=path.parent, suffix='.npy', delete=False) as tmp:
        np.save(tmp, array)
        tmp.flush()
        os.fsync(tmp.fileno())
    os.replace(tmp.name, path)


def member_values(mdp: MemberMDP, gamma: float = DEFAULT_GAMMA, tol: float = 1e-6,
                  cache_dir: Path | None = None) -> tuple[NDArray[np.float64], bool]:
    """
    Return the value-iteration values V of a member MDP, cached by model and solver settings.

    :param mdp: the model.
    :param gamma: discount factor.
    :param tol: value-iteration tolerance.
    :param cache_dir: cache folder; None solves without caching.
    :return: (V, shape (S,); True if it was solved now).
    :raises MemberModelTooLarge: above ``MAX_MEMBER_STATES``, before solving or loading.
    :raises RuntimeError: if value iteration does not converge.
    """
    mdp.check_size()

    def solve() -> NDArray[np.float64]:
        solution = value_iteration(mdp, gamma, tol, 100_000, with_q=False)
        if not solution.converged:
            raise RuntimeError('member value iteration did not converge')
        return solution.values

    key = _key(building_key(mdp.building), mdp.params, gamma, tol)
    path = None if cache_dir is None else Path(cache_dir) / f'member-{key}.npy'
    return cached_array(path, solve, (mdp.n_states,))


def leader_q(mdp: LeaderTables, kind: str, gamma: float = DEFAULT_GAMMA, seed: int = 0,
             cache_dir: Path | None = None) -> tuple[NDArray[np.float64], bool]:
    """
    Return the leader's Q-table of the given kind, cached by model, kind and settings.

    ``'mdp'`` is Q of the value-iteration solution; ``'q_learning'`` starts from it ("we
    have only taken references from the MDP policy") and trains with eq. (8), bootstrapping
    on the solution's V, on the model's own sampled transitions. Training also stores the
    table's standard errors (:func:`leader_q_stderr`).

    :param mdp: the leader model.
    :param kind: one of :data:`LEADER_POLICIES`.
    :param gamma: discount factor.
    :param seed: seed of the training.
    :param cache_dir: cache folder; None computes without caching.
    :return: (Q, shape (S, A); True if it was computed now).
    :raises ValueError: for an unknown kind.
    """
    if kind not in LEADER_POLICIES:
        raise ValueError(f'leader policy must be one of {LEADER_POLICIES}, got {kind!r}')
    path = _leader_path(mdp, kind, gamma, seed, cache_dir)
    if kind == 'mdp':
        def solve() -> NDArray[np.float64]:
            solution = leader_solution(mdp, gamma)
            assert solution.q is not None
            return np.ascontiguousarray(solution.q)
        return cached_array(path, solve, (mdp.n_states, mdp.n_actions))
    return cached_array(path, lambda: _train_leader(mdp, gamma, seed, cache_dir)[0],
                        (mdp.n_states, mdp.n_actions))


def leader_policy(mdp: LeaderTables, kind: str, dwell_s: float, gamma: float = DEFAULT_GAMMA,
                  cache_dir: Path | None = None, belief: GoalBelief | None = None,
                  transit: TransitRisk | None = None) -> tuple[LeaderPolicy, bool]:
    """
    Return the live leader's policy of the given kind, from cached tables.

    ``'mdp'``: the value-iteration table. ``'q_learning'``: the eq. (8) table with its
    standard errors and the value-iteration table as the reference its noise is tested
    against (``leader_policy`` module docstring, ``docs/team.md``).

    :param mdp: the leader model.
    :param kind: one of :data:`LEADER_POLICIES`.
    :param dwell_s: sim time a robot keeps a policy order [s].
    :param gamma: discount factor.
    :param cache_dir: cache folder; None computes without caching.
    :param belief: the goal belief the policy plans on (``LeaderPolicy``), or None.
    :param transit: the travel risk its orders are valued with (``LeaderPolicy``), or None.
    :return: (the policy, True if its table was computed now).
    :raises ValueError: for an unknown kind.
    """
    q, computed = leader_q(mdp, kind, gamma, cache_dir=cache_dir)
    if kind == 'mdp':
        return LeaderPolicy(mdp, q, dwell_s, belief=belief, gamma=gamma,
                            transit=transit), computed
    return LeaderPolicy(mdp, q, dwell_s, q_stderr=leader_q_stderr(mdp, gamma, cache_dir=cache_dir),
                        reference=leader_q(mdp, 'mdp', gamma, cache_dir=cache_dir)[0],
                        belief=belief, gamma=gamma, transit=transit), computed


def leader_q_stderr(mdp: LeaderTables, gamma: float = DEFAULT_GAMMA, seed: int = 0,
                    cache_dir: Path | None = None) -> NDArray[np.float64]:
    """
    Return the standard errors of the trained leader table of :func:`leader_q`, cached.

    The training's own measure of its noise (``learners.eq8_noise``): how far each learned
    entry may lie from the value eq. (8) converges to. ``LeaderPolicy(q_stderr=...)``
    gives no order whose learned advantage over NOOP is within it.

    :param mdp: the leader model.
    :param gamma: discount factor.
    :param seed: seed of the training (as for :func:`leader_q`).
    :param cache_dir: cache folder; None trains without caching.
    :return: the standard errors, shape (S, A).
    """
    path = _leader_path(mdp, 'q_learning-stderr', gamma, seed, cache_dir)
    return cached_array(path, lambda: _train_leader(mdp, gamma, seed, cache_dir)[1],
                        (mdp.n_states, mdp.n_actions))[0]


_SOLVED: weakref.WeakKeyDictionary[LeaderTables, dict[float, Solution]] = (
    weakref.WeakKeyDictionary())


def leader_solution(mdp: LeaderTables, gamma: float = DEFAULT_GAMMA) -> Solution:
    """
    Return the value-iteration solution of a leader model (tol 1e-6), solved once a process.

    The ``mdp`` table, the eq. (8) training and the eq. (7) training all start from it;
    on a fresh cache each solved it again (four_rooms: 284 s each). Kept while the model
    lives; the solution is not to be written to.
    """
    solved = _SOLVED.setdefault(mdp, {})
    if gamma not in solved:
        solved[gamma] = value_iteration(mdp, gamma, 1e-6)
    return solved[gamma]


def lumped_key(mdp: LeaderTables) -> tuple[str, ...]:
    """Return what a lumped model's cache keys add (nothing for the full encoding's)."""
    return ('robots alike',) if isinstance(mdp, LumpedLeaderMDP) else ()


def _leader_path(mdp: LeaderTables, kind: str, gamma: float, seed: int,
                 cache_dir: Path | None) -> Path | None:
    table = kind.removesuffix('-stderr')
    key = _key(mdp.n_agents, mdp.n_partitions, mdp.n_goals, mdp.params, table, gamma, seed,
               LEADER_TRAINING_STEPS, LEADER_TRAINING_ENVS, LEADER_LEARNING_RATE,
               *lumped_key(mdp))
    return None if cache_dir is None else Path(cache_dir) / f'leader-{kind}-{key}.npy'


def _train_leader(mdp: LeaderTables, gamma: float, seed: int, cache_dir: Path | None
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Train the eq. (8) leader table; store it and its standard errors; return both."""
    solution = leader_solution(mdp, gamma)
    assert solution.q is not None
    config = LearnerConfig(alpha=LEADER_LEARNING_RATE, gamma=gamma, rule='eq8',
                           epsilon=EpsilonSchedule(start=0.2, end=0.05,
                                                   decay_steps=LEADER_TRAINING_STEPS))
    result = train_batch(mdp, config, n_envs=LEADER_TRAINING_ENVS,
                         n_steps=LEADER_TRAINING_STEPS, rng=np.random.default_rng(seed),
                         q_init=solution.q, values=solution.values, measure_noise=True)
    assert result.stderr is not None
    for kind, table in (('q_learning', result.q), ('q_learning-stderr', result.stderr)):
        path = _leader_path(mdp, kind, gamma, seed, cache_dir)
        if path is not None:
            _store(path, table)
    return result.q, result.stderr
