"""
The leader model's backup engine: Q, max_a Q and the split backup, factor by factor.

The transition of :class:`~hrl_search_core.leader.model.LeaderModel` is the product
of the independent factors of Fig. 2, so the backup contracts the value tensor one
factor axis at a time (:meth:`LeaderKernel.expect`) and never builds an ``S x S``
matrix. At the paper's size a backup is a few dozen numpy calls on 10^4 numbers, so
the calls are prepared once (:class:`_Workspace`) and replayed each sweep. The kernel
reads the model only through its public attributes (``shape``, the digit axes,
``factor_weights``, ``state_rewards``, ``decode_action``); the model does not know it.
"""

from __future__ import annotations

import threading
from typing import Any, TYPE_CHECKING

from hrl_search_core.leader.model import ActionKind
from hrl_search_core.mdp import tie_floor
from hrl_search_core.solvers import JacobiGain
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.leader.model import LeaderModel

_Plan = list[list[tuple[list[int], NDArray[np.float64]]]]
"""Row operations of the factored backup, per factor (see LeaderKernel._contraction_plan)."""
_Call = tuple[Any, tuple[Any, ...], dict[str, Any]]
"""One prepared numpy call: function, positional and keyword arguments."""


class LeaderKernel:
    """
    The tuned backups of one leader model; keeps its buffers, one workspace per thread.

    :param model: the model; read, never changed.
    """

    def __init__(self, model: LeaderModel) -> None:
        """Prepare what every backup shares; the contraction plan is built on first use."""
        self.model = model
        shape = model.shape
        self._reward_t = np.ascontiguousarray(self._cs_major(model.state_rewards()).T)
        self._view_shapes = [
            (int(np.prod(shape[:c_axis], dtype=np.int64)), shape[c_axis],
             int(np.prod(shape[c_axis + 1:sb_axis], dtype=np.int64)), 2,
             int(np.prod(shape[sb_axis + 1:], dtype=np.int64)))
            for c_axis, sb_axis in zip(model.c_axes, model.sb_axes)]
        """Per agent i, the (X, r, Y, 2, Z) reshape that splits out c_i and sb_i."""
        self._plan_cache: _Plan = []
        self._stay: NDArray[np.float64] | None = None
        self._jacobi = JacobiGain(self.stay_probabilities)
        self._local = threading.local()

    @property
    def n_factor_entries(self) -> int:
        """Entries of the stored factor tables the backup uses (what stands in for T)."""
        p, r, q = self.model.n_agents, self.model.n_partitions, self.model.n_goals
        agent_ctx = 2 ** p * r ** p * 2 ** p
        return p * (3 ** r * r * 2) * 2 * 2 + r * agent_ctx * 3 + q * agent_ctx * 2

    def _contraction_plan(self, support: bool) -> _Plan:
        """
        Return the model's ``factor_weights`` as the row operations of :class:`_Workspace`.

        One list per factor, one ``(terms, weights)`` per next-digit row v: ``terms``
        lists the current digits u whose weight is not a 0-d zero, and ``weights``
        stacks their weights, shape (len(terms), S / radix), or (len(terms), 1) if
        all are 0-d; each array weight is expanded to every digit but the factor's
        own, in the cyclic order following it, and flattened, so every product is
        one contiguous loop. A row that is one 0-d unit weight has ``weights`` of
        size 0 (a copy).
        """
        n = len(self.model.shape)
        plan: _Plan = []
        for axis, rows in self.model.factor_weights(support):
            rest = list(range(axis, n - 1)) + list(range(axis))
            factor = []
            for row in rows:
                terms = [u for u, weight in enumerate(row)
                         if not (weight.ndim == 0 and float(weight) == 0.0)]
                if len(terms) == 1 and row[terms[0]].ndim == 0 and float(row[terms[0]]) == 1.0:
                    factor.append((terms, np.empty((1, 0))))
                elif all(row[u].ndim == 0 for u in terms):
                    factor.append((terms, np.array([[float(row[u])] for u in terms])))
                else:
                    full = [np.broadcast_to(row[u], self.model.shape)[(slice(None),) * axis + (0,)]
                            for u in terms]
                    factor.append((terms, np.stack([
                        np.ascontiguousarray(f.transpose(rest)).reshape(-1) for f in full])))
            plan.append(factor)
        return plan

    def _workspace(self) -> _Workspace:
        """Return this thread's backup workspace, built on first use."""
        workspace: _Workspace | None = getattr(self._local, 'workspace', None)
        if workspace is None:
            if not self._plan_cache:
                self._plan_cache = self._contraction_plan(False)
            workspace = _Workspace(self.model, self._view_shapes, self._plan_cache)
            self._local.workspace = workspace
        return workspace

    def _cs_major(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """View values of shape (S,) as (C-Sb digits, A-B-G digits)."""
        n_cs = (2 * self.model.n_partitions) ** self.model.n_agents
        return np.asarray(values, dtype=np.float64).reshape(n_cs, -1)

    def expect(self, next_values: NDArray[np.float64], support: bool = False
               ) -> NDArray[np.float64]:
        """
        Return U(x) = E[W(s') | x] for every post-action state x, one factor at a time.

        ``x`` has the current A, B, G and the C, Sb the action has set; the
        expectation is over A', B', G' of Fig. 2. ``Q(s, a) = U(x(s, a))`` for
        ``W = R + gamma V``.

        :param next_values: W, shape (S,).
        :param support: count successors instead (see :meth:`n_transitions`).
        :return: U, shape (S,).
        """
        workspace = (_Workspace(self.model, self._view_shapes, self._contraction_plan(True))
                     if support else self._workspace())
        np.copyto(workspace.inputs, self._cs_major(next_values).T)
        return workspace.contract().copy()

    def _post_values(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """
        Return U for ``W = R + gamma V``, in this thread's workspace (valid until the next call).

        W is built directly in the contraction's digit order.
        """
        workspace = self._workspace()
        np.multiply(self._cs_major(values).T, gamma, out=workspace.inputs)
        workspace.inputs += self._reward_t
        return workspace.contract()

    def _action_view(self, post: NDArray[np.float64], action: int
                     ) -> tuple[NDArray[np.float64], tuple[int, ...]]:
        """
        Q[:, action] as a broadcast view of U, over a 5-axis reshape of the radix.

        Only the axes the action sets (c_i and sb_i) are split out, which keeps
        numpy's iteration cheap: the shape is ``(X, r, Y, 2, Z)``.

        :param post: U, shape (S,).
        :param action: action index.
        :return: (view of shape ``shape``, shape).
        """
        kind, agent, j = self.model.decode_action(action)
        shape = self._view_shapes[max(agent, 0)]
        u5 = post.reshape(shape)
        if kind is ActionKind.ASSIGN:
            return np.broadcast_to(u5[:, j:j + 1, :, 1:2, :], shape), shape
        if kind is ActionKind.STANDBY:
            return np.broadcast_to(u5[:, :, :, 0:1, :], shape), shape
        return u5, shape

    def q_backup(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """
        Return ``Q[s, a] = sum_s' T(s, a, s') (R(s') + gamma V(s'))``.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :return: Q, shape (S, A).
        """
        post = self._post_values(values, gamma)
        q = np.empty((self.model.n_states, self.model.n_actions))
        for action in range(self.model.n_actions):
            view, shape = self._action_view(post, action)
            q[:, action].reshape(shape)[...] = view
        return q

    def greedy_backup(self, values: NDArray[np.float64], gamma: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """
        Return ``(max_a Q, greedy action)`` without storing Q (lowest index on ties, ``TIE_RTOL``).

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :return: (new values, shape (S,); greedy actions, shape (S,)).
        """
        self._post_values(values, gamma)
        post = self._workspace().result
        best = self._workspace().best_values(np.empty(self.model.n_states))
        floor = tie_floor(best)
        arg = np.zeros(self.model.n_states, dtype=np.int64)
        tied = np.empty(self.model.n_states, dtype=bool)
        # Highest index first, so the lowest tied action is written last.
        for action in range(self.model.n_actions - 1, -1, -1):
            view, shape = self._action_view(post, action)
            np.greater_equal(view, floor.reshape(shape), out=tied.reshape(shape))
            np.copyto(arg, action, where=tied)
        return best, arg

    def value_backup(self, values: NDArray[np.float64], gamma: float,
                     out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """
        Return ``max_a Q(s, a)`` for every state, without Q or the policy (value iteration).

        Agent i's actions set its (c_i, sb_i) to (j, 1) for some j or to (c_i, 0), and
        NOOP keeps a pair that is one of these, so the max over all actions is, agent
        by agent, the best active partition against standing by; a max is exact in any
        order, so this equals ``greedy_backup(values, gamma)[0]`` bit for bit.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :param out: array of shape (S,) to write the result into (not ``values``); a
            new one if None.
        :return: new values, shape (S,).
        """
        self._post_values(values, gamma)
        return self._workspace().best_values(np.empty(self.model.n_states) if out is None else out)

    def stay_probabilities(self) -> NDArray[np.float64]:
        """
        Return ``P(s' = x | x)`` for every post-action state x: no factor of Fig. 2 moves.

        Every factor keeps its digit: A given B' = B, then B and G; a product of the
        diagonal weights of :meth:`_factor_weights`. Built once (one array of S).

        :return: shape (S,).
        """
        if self._stay is None:
            stay = np.ones(self.model.shape)
            for axis, rows in self.model.factor_weights(False):
                for v, row in enumerate(rows):
                    keep = (slice(None),) * axis + (v,)
                    stay[keep] *= np.broadcast_to(row[v], self.model.shape)[keep]
            self._stay = stay.reshape(-1)
        return self._stay

    def split_value_backup(self, values: NDArray[np.float64], gamma: float,
                           out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """
        Return the split backup of :func:`~hrl_search_core.solvers.split_backup`, without Q.

        Chance never changes C or Sb, so s can follow s only through the actions
        that leave every assignment as it is (NOOP, an active agent sent to its own
        partition, a standby agent put on standby): all lead to x = s, and s' = s
        with ``stay(s)`` (:meth:`stay_probabilities`). Their Jacobi value is
        ``V + (U(s) - V) / (1 - gamma stay(s))``; every other action has no
        self-loop, so its Jacobi value is its Q, and the result is
        ``max(value_backup, that value)``.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :param out: array of shape (S,) to write the result into (not ``values``); a
            new one if None.
        :return: new values, shape (S,).
        """
        best = self.value_backup(values, gamma, out)
        workspace = self._workspace()
        jacobi = self._jacobi.values(workspace.result, values, gamma, workspace.scratch)
        return np.maximum(best, jacobi, out=best)

    def n_transitions(self) -> int:
        """
        Count the (s, a, s') with T > 0, from the factors (nothing is enumerated).

        :return: the number of nonzero transition entries.
        """
        post = self.expect(np.ones(self.model.n_states), support=True)
        return int(sum(float(self._action_view(post, a)[0].sum())
                       for a in range(self.model.n_actions)))


class _Workspace:
    """
    Buffers and prepared numpy calls of the factored backup, reused from sweep to sweep.

    At the paper's size a backup is a few dozen numpy calls on 10^4 numbers, so
    building their views and allocating their buffers (page faults) anew each
    sweep would cost as much as the arithmetic. One workspace per model and
    thread (see :meth:`LeaderKernel._workspace`).
    """

    def __init__(self, mdp: LeaderModel, view_shapes: list[tuple[int, int, int, int, int]],
                 plan: _Plan) -> None:
        """
        Allocate the buffers and prepare the calls of :meth:`contract` and :meth:`best_values`.

        :param mdp: the model.
        :param view_shapes: per agent, the reshape that splits out its c_i and sb_i.
        :param plan: its contraction plan (:meth:`LeaderKernel._contraction_plan`).
        """
        size = mdp.n_states
        buffers = (np.empty(size), np.empty(size))
        scratch = np.empty(size)
        self.scratch = scratch
        """Products of :meth:`contract`; free for the caller between contractions."""
        self.inputs = buffers[0].reshape(-1, (2 * mdp.n_partitions) ** mdp.n_agents)
        """W, shape (A-B-G digits, C-Sb digits): the contraction's order; overwritten."""
        self._calls: list[_Call] = []
        for k, factor in enumerate(plan):
            src = buffers[k % 2].reshape(len(factor), -1)
            dst = buffers[(k + 1) % 2].reshape(-1, len(factor))
            for v, (terms, weights) in enumerate(factor):
                self._add_row(src, dst[:, v], terms, weights, scratch)
        self.result = buffers[len(plan) % 2]
        """U of the last :meth:`contract`, shape (S,), in the encoding's order."""
        # Agent-wise max of value_backup: the best active partition (reduce over c_i at
        # sb_i = 1), then against standing by (sb_i = 0); one shared buffer pair.
        active = np.empty(size // (2 * mdp.n_partitions))
        mine = np.empty(size // 2)
        self._agents: list[tuple[tuple[int, ...], NDArray[np.float64], list[_Call]]] = []
        for shape in view_shapes:
            x, r, y, _, z = shape
            u5 = self.result.reshape(shape)
            best_active = active[:x * y * z].reshape(x, 1, y, 1, z)
            mine5 = mine.reshape(x, r, y, 1, z)
            self._agents.append((shape, mine5, [
                (np.maximum.reduce, (u5[:, :, :, 1:2, :],),
                 {'axis': 1, 'keepdims': True, 'out': best_active}),
                (np.maximum, (u5[:, :, :, 0:1, :], best_active), {'out': mine5})]))

    def _add_row(self, src: NDArray[np.float64], out: NDArray[np.float64], terms: list[int],
                 weights: NDArray[np.float64], scratch: NDArray[np.float64]) -> None:
        """Prepare ``out = sum_u weights[u] src[u]`` over ``terms``, left to right."""
        if not terms:
            self._calls.append((np.copyto, (out, 0.0), {}))
        elif weights.size == 0:
            self._calls.append((np.copyto, (out, src[terms[0]]), {}))
        elif len(terms) == 1:
            self._calls.append((np.multiply, (src[terms[0]], weights[0]), {'out': out}))
        else:
            consecutive = terms == list(range(terms[0], terms[-1] + 1))
            rows = src[terms[0]:terms[-1] + 1] if consecutive else src[terms]
            products = scratch[:rows.size].reshape(rows.shape)
            if consecutive:
                self._calls.append((np.multiply, (rows, weights), {'out': products}))
            else:
                self._calls.append((_take_multiply, (src, terms, weights, products), {}))
            # Explicit adds: np.add.reduce over the leading axis is slower here.
            self._calls.append((np.add, (products[0], products[1]), {'out': out}))
            for extra in products[2:]:
                self._calls.append((np.add, (out, extra), {'out': out}))

    def contract(self) -> NDArray[np.float64]:
        """
        Contract :attr:`inputs` factor by factor, as prepared.

        The factor digits are the last ones of the encoding and are contracted in
        order, each read as the leading axis and written as the trailing one, so
        after the last factor U is in the encoding's own order, with no transpose.
        Each row sums the same products in the same order as
        ``sum_u w[v][u] W[u]`` (multiplying by a 0-d one is exact), so U does not
        depend on the layout, bit for bit.

        :return: U, shape (S,), in the encoding's order; a buffer of this workspace.
        """
        for func, args, kwargs in self._calls:
            func(*args, **kwargs)
        return self.result

    def best_values(self, out: NDArray[np.float64]) -> NDArray[np.float64]:
        """
        Write ``max_a Q`` of the last :meth:`contract` into ``out`` (see ``value_backup``).

        :param out: shape (S,).
        :return: out.
        """
        for k, (shape, mine, calls) in enumerate(self._agents):
            for func, args, kwargs in calls:
                func(*args, **kwargs)
            view = out.reshape(shape)
            if k == 0:
                np.copyto(view, mine)
            else:
                np.maximum(view, mine, out=view)
        return out


def _take_multiply(src: NDArray[np.float64], terms: list[int], weights: NDArray[np.float64],
                   out: NDArray[np.float64]) -> None:
    """Multiply the rows ``terms`` of ``src`` by ``weights`` into ``out``."""
    np.multiply(np.take(src, terms, axis=0), weights, out=out)
