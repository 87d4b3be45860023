"""
Dynamic-programming solvers for any :class:`~hrl_search_core.mdp.FactoredMDP`.

Both solvers only call the model's backup, so they never see a transition
matrix: the model computes ``Q = R + gamma * E[V(s')]`` from its own factored
structure. A model that is also a :class:`~hrl_search_core.mdp.GreedyBackup`
(the leader and member MDPs) is swept without storing Q, which keeps memory at
a few vectors of length S for the large sizes; one that is a
:class:`~hrl_search_core.mdp.ValueBackup` (the leader MDP) is swept without
computing the policy either, which is then found once from the final values,
and writes each sweep into the array the sweep before last used.

Value iteration splits self-loops (the Jacobi form, Puterman 1994, section 6.3.3)
when the model says how: a :class:`~hrl_search_core.mdp.SplitValueBackup` (the
leader and member MDPs, through :class:`JacobiGain`) or a
:class:`~hrl_search_core.mdp.SelfLoops` (:class:`TabularMDP`); see
:func:`split_backup`. The paper's models keep
most states as they are under some action (the leader's that change no
assignment, the member's Stay), so this takes 16-25 sweeps where the plain form
takes 175-210.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
import logging

from hrl_search_core.mdp import (FactoredMDP, greedy_actions, GreedyBackup, SelfLoops,
                                 SplitValueBackup, tie_floor, ValueBackup)
import numpy as np
from numpy.typing import NDArray


_LOG = logging.getLogger(__name__)

_Sweep = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]
"""One value-iteration sweep: (V, array to write into) -> the next V."""

DEFAULT_GAMMA = 0.9
"""Discount factor used by the tables and benchmarks; the paper gives none."""


@dataclass(frozen=True)
class Solution:
    """The result of a solver."""

    values: NDArray[np.float64]
    """V, shape (S,): the last value iterate."""
    q: NDArray[np.float64] | None
    """Q = R + gamma E[V(s')], shape (S, A), from the final values; None if not asked for."""
    policy: NDArray[np.int64]
    """Greedy action per state, shape (S,), lowest index on ties (``mdp.TIE_RTOL``)."""
    sweeps: int
    """Number of full Bellman backups performed."""
    converged: bool
    """True if the stopping test passed before the iteration cap."""
    split_self_loops: bool = False
    """True if the sweeps used the Jacobi form (:func:`split_backup`), False if the plain one."""


def _greedy(mdp: FactoredMDP, values: NDArray[np.float64], gamma: float
            ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    if isinstance(mdp, GreedyBackup):
        new, policy = mdp.greedy_backup(values, gamma)
        return np.asarray(new, dtype=np.float64), np.asarray(policy, dtype=np.int64)
    q = mdp.q_backup(values, gamma)
    return q.max(axis=1), greedy_actions(q)


def _value_backup(mdp: FactoredMDP, values: NDArray[np.float64],
                  out: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
    if isinstance(mdp, ValueBackup):
        return np.asarray(mdp.value_backup(values, gamma, out=out), dtype=np.float64)
    return _greedy(mdp, values, gamma)[0]


def split_backup(q: NDArray[np.float64], values: NDArray[np.float64],
                 self_loops: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
    """
    Return the split value backup: per state, the larger of the plain and the Jacobi backups.

    The Jacobi backup solves each action's self-loop in closed form,
    ``J(s, a) = (Q(s, a) - gamma p V(s)) / (1 - gamma p)`` with ``p = P(s | s, a)``:
    the value of repeating a until the state changes, then following V (Puterman
    1994, section 6.3.3). ``max_a Q`` and ``max_a J`` are both monotone
    gamma-contractions with the fixed point V*, so their larger one is too, and
    the stopping test keeps its meaning. ``J(s, a) >= Q(s, a)`` exactly when
    ``Q(s, a) >= V(s)``, so while the iterates rise the larger one is ``max_a J``,
    the textbook Jacobi backup. It is much faster where states mostly keep
    themselves: ``J = V + (Q - V) / (1 - gamma p)`` moves V a factor
    ``1 / (1 - gamma p)`` further towards Q.

    :param q: Q of ``values``, shape (S, A).
    :param values: V, shape (S,).
    :param self_loops: ``P(s | s, a)``, shape (S, A).
    :param gamma: discount factor in [0, 1).
    :return: the new values, shape (S,).
    """
    jacobi = (q - gamma * self_loops * values[:, None]) / (1.0 - gamma * self_loops)
    return np.maximum(q.max(axis=1), jacobi.max(axis=1))


class JacobiGain:
    """
    The Jacobi form of a backup for a model whose in-place actions lead to s itself.

    Where an action's post-action state is s, which chance keeps with probability
    ``stay(s)``, its Jacobi value (:func:`split_backup`) is
    ``V + (U(s) - V) / (1 - gamma stay(s))`` with U the expectation of ``R + gamma V``
    over chance. The leader's and the member's split backups both take it from here;
    the gain ``1 / (1 - gamma stay)`` is kept for the last gamma.
    """

    def __init__(self, stay: Callable[[], NDArray[np.float64]]) -> None:
        """
        Keep the source of the stay probabilities, called on first use.

        :param stay: returns ``stay(s)``, shape (S,).
        """
        self._stay = stay
        self._gain: tuple[float, NDArray[np.float64]] | None = None

    def values(self, post: NDArray[np.float64], values: NDArray[np.float64], gamma: float,
               out: NDArray[np.float64]) -> NDArray[np.float64]:
        """
        Write ``V + (U - V) / (1 - gamma stay)`` into ``out``.

        :param post: U, shape (S,).
        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :param out: shape (S,), neither ``post`` nor ``values``.
        :return: out.
        """
        if self._gain is None or self._gain[0] != gamma:
            self._gain = (gamma, 1.0 / (1.0 - gamma * self._stay()))
        np.subtract(post, values, out=out)
        np.multiply(out, self._gain[1], out=out)
        np.add(out, values, out=out)
        return out


def _split_sweep(mdp: FactoredMDP, gamma: float) -> _Sweep | None:
    """Return ``sweep(values, out) -> V`` in the split form if the model offers it, else None."""
    if isinstance(mdp, SplitValueBackup):
        split = mdp
        return lambda values, out: split.split_value_backup(values, gamma, out=out)
    if not isinstance(mdp, SelfLoops):
        return None
    self_loops = np.asarray(mdp.self_loop_probabilities(), dtype=np.float64)
    return lambda values, out: split_backup(mdp.q_backup(values, gamma), values, self_loops,
                                            gamma)


def _check(mdp: FactoredMDP, gamma: float, tol: float, max_iter: int) -> None:
    if not 0.0 <= gamma < 1.0:
        raise ValueError(f'gamma must be in [0, 1), got {gamma}')
    if tol <= 0.0:
        raise ValueError(f'tol must be > 0, got {tol}')
    if max_iter < 1:
        raise ValueError(f'max_iter must be >= 1, got {max_iter}')
    if mdp.n_states < 1 or mdp.n_actions < 1:
        raise ValueError('the MDP has no states or no actions')


def value_iteration(
    mdp: FactoredMDP,
    gamma: float,
    tol: float = 1e-6,
    max_iter: int = 100_000,
    values: NDArray[np.float64] | None = None,
    with_q: bool = True,
    split_self_loops: bool = True,
) -> Solution:
    """
    Solve an MDP by value iteration, ``V_{k+1}(s) = max_a Q_k(s, a)``, or its split form.

    :param mdp: the model.
    :param gamma: discount factor in [0, 1).
    :param tol: stop when ``max_s |V_{k+1}(s) - V_k(s)| < tol``.
    :param max_iter: cap on the number of sweeps.
    :param values: initial V, shape (S,); zeros if None.
    :param with_q: also return Q of the final values, shape (S, A) (one more backup).
    :param split_self_loops: sweep with :func:`split_backup` (same fixed point, fewer
        sweeps) if the model offers it (see the module docstring); models that do not
        are swept plainly, and ``Solution.split_self_loops`` says which was used.
    :return: the solution; ``policy`` is greedy with respect to the returned values.
    :raises ValueError: if gamma, tol or max_iter is out of range, or ``values`` has the
        wrong shape.
    """
    _check(mdp, gamma, tol, max_iter)
    sweep = _split_sweep(mdp, gamma) if split_self_loops else None
    split = sweep is not None
    if sweep is None:
        sweep = partial(_value_backup, mdp, gamma=gamma)
    v = np.zeros(mdp.n_states) if values is None else np.array(values, dtype=np.float64)
    if v.shape != (mdp.n_states,):
        raise ValueError(f'values has shape {v.shape}, expected ({mdp.n_states},)')
    converged = False
    sweeps = 0
    spare, diff = np.empty_like(v), np.empty_like(v)
    while sweeps < max_iter:
        new = np.asarray(sweep(v, spare), dtype=np.float64)
        sweeps += 1
        np.subtract(new, v, out=diff)
        delta = float(np.abs(diff, out=diff).max())
        v, spare = new, v
        if delta < tol:
            converged = True
            break
    if not converged:
        _LOG.warning('value iteration stopped at max_iter=%d before reaching tol=%g',
                     max_iter, tol)
    q: NDArray[np.float64] | None = None
    if with_q:
        q = mdp.q_backup(v, gamma)
        policy = greedy_actions(q)
    else:
        _, policy = _greedy(mdp, v, gamma)
    return Solution(values=v, q=q, policy=policy, sweeps=sweeps, converged=converged,
                    split_self_loops=split)


def policy_iteration(
    mdp: FactoredMDP,
    gamma: float,
    tol: float = 1e-6,
    max_iter: int = 1_000,
    eval_sweeps: int = 50,
    with_q: bool = True,
) -> Solution:
    """
    Solve an MDP by modified policy iteration (iterative policy evaluation).

    Each round evaluates the current policy with at most ``eval_sweeps`` backups
    ``V(s) <- Q(s, pi(s))`` (stopping early once they move less than ``tol``),
    then improves it greedily, keeping the current action on ties so the
    policy cannot cycle between equal actions. It stops when the policy is
    stable and the Bellman residual ``max_s |max_a Q(s, a) - V(s)|`` is below
    ``tol``.

    :param mdp: the model.
    :param gamma: discount factor in [0, 1).
    :param tol: residual tolerance.
    :param max_iter: cap on improvement rounds.
    :param eval_sweeps: cap on evaluation backups per round (>= 1).
    :param with_q: return Q of the final values, shape (S, A).
    :return: the solution; ``sweeps`` counts every backup, evaluation ones included.
    :raises ValueError: if an argument is out of range.
    """
    _check(mdp, gamma, tol, max_iter)
    if eval_sweeps < 1:
        raise ValueError(f'eval_sweeps must be >= 1, got {eval_sweeps}')
    states = np.arange(mdp.n_states)
    v = np.zeros(mdp.n_states)
    q = mdp.q_backup(v, gamma)
    policy = greedy_actions(q)
    sweeps = 1
    converged = False
    for _ in range(max_iter):
        for _ in range(eval_sweeps):
            new = mdp.q_backup(v, gamma)[states, policy]
            sweeps += 1
            delta = float(np.max(np.abs(new - v)))
            v = new
            if delta < tol:
                break
        q = mdp.q_backup(v, gamma)
        sweeps += 1
        best = q.max(axis=1)
        keep = q[states, policy] >= tie_floor(best)
        improved = np.where(keep, policy, greedy_actions(q)).astype(np.int64)
        residual = float(np.max(np.abs(best - v)))
        stable = bool(np.array_equal(improved, policy))
        policy = improved
        if stable and residual < tol:
            converged = True
            v = best
            break
    if not converged:
        _LOG.warning('policy iteration stopped at max_iter=%d before reaching tol=%g',
                     max_iter, tol)
    return Solution(values=v, q=q if with_q else None, policy=policy, sweeps=sweeps,
                    converged=converged)


class TabularMDP:
    """
    A small MDP given by dense arrays, for tests and examples (never for the paper's sizes).

    ## Description
    Any finite MDP with ``transition[s, a, s']`` and ``reward[s, a]`` arrays.

    ## Action Space
    ``0 .. A - 1``.

    ## Observation Space
    ``0 .. S - 1``.

    ## Rewards
    ``reward[s, a]``, the expected reward of taking a in s.

    ## Starting State
    Chosen by the caller.

    ## Termination
    None; make a state absorbing with zero reward to end an episode.
    """

    def __init__(self, transition: NDArray[np.float64], reward: NDArray[np.float64]) -> None:
        """
        Check and keep the arrays.

        :param transition: P[s, a, s'], shape (S, A, S); each P[s, a, :] sums to 1.
        :param reward: R[s, a], shape (S, A).
        :raises ValueError: if shapes disagree, P has negative entries or rows not summing to 1.
        """
        p = np.asarray(transition, dtype=np.float64)
        r = np.asarray(reward, dtype=np.float64)
        if p.ndim != 3 or p.shape[0] != p.shape[2] or r.shape != p.shape[:2]:
            raise ValueError(f'transition shape {p.shape} and reward shape {r.shape} disagree')
        if (p < 0).any() or not np.allclose(p.sum(axis=-1), 1.0):
            raise ValueError('transition rows must be probability vectors')
        self.transition, self.reward = p, r

    @property
    def n_states(self) -> int:
        """Return the number of states S."""
        return int(self.transition.shape[0])

    @property
    def n_actions(self) -> int:
        """Return the number of actions A."""
        return int(self.transition.shape[1])

    def q_backup(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """
        Return ``Q[s, a] = R[s, a] + gamma sum_s' P[s, a, s'] V(s')``.

        :param values: V, shape (S,).
        :param gamma: discount factor.
        :return: Q, shape (S, A).
        """
        return self.reward + gamma * (self.transition @ np.asarray(values))

    def self_loop_probabilities(self) -> NDArray[np.float64]:
        """
        Return ``P(s | s, a)`` for the split form of value iteration.

        :return: shape (S, A).
        """
        return np.ascontiguousarray(np.diagonal(self.transition, axis1=0, axis2=2).T)

    def sample_step(self, states: NDArray[np.int64], actions: NDArray[np.int64],
                    rng: np.random.Generator) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """
        Sample one transition per pair by inverse-CDF over P[s, a, :].

        :param states: shape (N,).
        :param actions: shape (N,).
        :param rng: source of randomness.
        :return: (next states, shape (N,); rewards R[s, a], shape (N,)).
        """
        states = np.asarray(states, dtype=np.int64)
        actions = np.asarray(actions, dtype=np.int64)
        cdf = np.cumsum(self.transition[states, actions], axis=1)
        u = rng.random(len(states))[:, None]
        nxt = np.minimum((cdf < u).sum(axis=1), self.n_states - 1).astype(np.int64)
        return nxt, self.reward[states, actions]
