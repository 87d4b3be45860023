"""
The member model's backup engine: Q, max_a Q and the split backup over every state at once.

The stochastic factors of Fig. 4 are folded into ``U = R + gamma V`` one array
operation each (:meth:`MemberKernel.q_backup`), then each action's Q is copied slice
by slice from the U its deterministic move leads to; no successor index arrays are
stored. The kernel reads :class:`~hrl_search_core.member.model.MemberModel` only
through its public attributes; the model does not know it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hrl_search_core.mdp import tie_floor
from hrl_search_core.member.model import N_ACTIONS
from hrl_search_core.solvers import JacobiGain
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hrl_search_core.member.model import MemberModel

# Block status digits as plain ints: numpy takes an IntEnum as a strong int64.
_UNKNOWN, _FRIENDLY, _HAZARDOUS = (s.value for s in BlockStatus)


class MemberKernel:
    """
    The tuned backups of one member model.

    :param model: the model; read, never changed.
    """

    def __init__(self, model: MemberModel) -> None:
        """Find where the split backup applies; the stay probabilities are built on first use."""
        self.model = model
        self._stay: NDArray[np.float64] | None = None
        self._jacobi = JacobiGain(self.stay_probabilities)
        # (cp, block, energy) where some action leaves the robot as it is (Stay, a move
        # into a wall), as a mask over ``shape``: there the post-move state is s itself.
        levels = np.arange(self.model.levels)
        in_place = np.zeros((self.model.r, self.model.x, self.model.levels), dtype=bool)
        for a in range(N_ACTIONS):
            here = ((self.model.dest_partition[:, :, a] == np.arange(self.model.r)[:, None])
                    & (self.model.dest_block[:, :, a] == np.arange(self.model.x)[None, :]))
            keeps_energy = np.maximum(levels - self.model.energy_cost[a], 0) == levels
            in_place |= here[:, :, None] & keeps_energy[None, None, :]
        self._in_place = in_place.transpose(0, 2, 1)[None, :, None, :, None, :, None, None]

    def q_backup(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """
        Return ``Q[s, a] = E[R(s') + gamma V(s') | s, a]`` for every state and action.

        Vectorised over the whole state array in two passes. First the
        stochastic factors of Fig. 4 are folded into ``U = R + gamma V``, taken
        as a function of the state just after the deterministic move
        (``ps`` latch, each goal, the fault, then the observation of the block
        entered, innermost first); each is one array operation. Then, for each
        action and each (partition, block, energy) digit triple, one slice of
        Q is copied from the slice of the folded U the move leads to (crossing
        a door takes the all-unknown ``Bc`` slice). No successor index arrays
        are stored: peak memory is Q plus about three state-sized arrays.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :return: Q, shape (S, 5), float64; a transposed view of an action-major (5, S)
            array, so ``q.max(axis=1)`` reads five contiguous rows.
        :raises ValueError: if ``values`` does not have shape (S,).
        """
        u = self._folded(values, gamma)
        q = np.empty((N_ACTIONS, self.model.n_states))
        for a in range(N_ACTIONS):
            self._action_values(u, a, q[a].reshape(self.model.shape))
        return q.T

    def greedy_backup(self, values: NDArray[np.float64], gamma: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """
        Return ``max_a Q`` and the greedy action without storing Q (used by the solvers).

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :return: (new values, shape (S,); greedy actions, shape (S,), lowest index on
            ties, ``mdp.TIE_RTOL``).
        :raises ValueError: if ``values`` does not have shape (S,).
        """
        u = self._folded(values, gamma)
        best, scratch = np.empty(self.model.n_states), np.empty(self.model.n_states)
        self._best_values(u, best, scratch)
        floor = tie_floor(best)
        policy = np.zeros(self.model.n_states, dtype=np.int64)
        # Highest index first, so the lowest tied action is written last.
        for a in range(N_ACTIONS - 1, -1, -1):
            self._action_values(u, a, scratch.reshape(self.model.shape))
            np.copyto(policy, a, where=scratch >= floor)
        return best, policy

    def split_value_backup(self, values: NDArray[np.float64], gamma: float,
                           out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """
        Return the split backup of :func:`~hrl_search_core.solvers.split_backup`, without Q.

        s can follow s only through an action that leaves the robot where it is
        (Stay, or a move into a wall, with no energy spent or none left): its
        post-move state is s itself, which Fig. 4 keeps with ``stay(s)``
        (:meth:`stay_probabilities`), so its Jacobi value is
        ``V + (U(s) - V) / (1 - gamma stay(s))``. Every other action has no self-loop.

        :param values: V, shape (S,).
        :param gamma: discount factor in [0, 1).
        :param out: array of shape (S,) to write the result into (not ``values``); a
            new one if None.
        :return: new values, shape (S,).
        :raises ValueError: if ``values`` does not have shape (S,).
        """
        u = self._folded(values, gamma)
        best = np.empty(self.model.n_states) if out is None else out
        scratch = np.empty(self.model.n_states)
        self._best_values(u, best, scratch)
        self._jacobi.values(u.reshape(-1), values, gamma, scratch)
        np.maximum(best.reshape(self.model.shape), scratch.reshape(self.model.shape),
                   out=best.reshape(self.model.shape), where=self._in_place)
        return best

    def stay_probabilities(self) -> NDArray[np.float64]:
        """
        Return the probability that Fig. 4 leaves each post-move state as it is, per state.

        Nothing moves: an unknown block entered is not observed, a fault-free robot
        gets no fault (by that status), no open goal is achieved there, and ps does
        not latch (it does when it is 0 and every block is known). Built once.

        :return: shape (S,).
        """
        if self._stay is None:
            p = self.model.params
            ps, cp, goals, _, _, block, status, fault = np.ix_(
                *(np.arange(n) for n in self.model.shape))
            seen = self.model.status_at[block, status]
            stay = (np.where(seen == _UNKNOWN, 1.0 - p.observe_probability, 1.0)
                    * np.where(fault == 1, 1.0, 1.0 - self.model.fault_by_status[seen])
                    * np.where((ps == 0) & self.model.all_known[status], 0.0, 1.0))
            for k in range(self.model.q):
                open_goal = ((goals >> (self.model.q - 1 - k)) & 1) == 0
                chance = p.goal_probability * self.model.goal_likelihood[k][cp, block]
                stay = stay * np.where(open_goal, 1.0 - chance, 1.0)
            self._stay = np.ascontiguousarray(
                np.broadcast_to(stay, self.model.shape), dtype=np.float64).reshape(-1)
        return self._stay

    def _best_values(self, u: NDArray[np.float64], out: NDArray[np.float64],
                     scratch: NDArray[np.float64]) -> None:
        """Write ``max_a Q`` from the folded U into ``out``, using ``scratch``; both shape (S,)."""
        self._action_values(u, 0, out.reshape(self.model.shape))
        for a in range(1, N_ACTIONS):
            self._action_values(u, a, scratch.reshape(self.model.shape))
            np.maximum(out, scratch, out=out)

    def _folded(self, values: NDArray[np.float64], gamma: float) -> NDArray[np.float64]:
        """Return E[R + gamma V] over the stochastic factors, per post-move state (``shape``)."""
        if values.shape != (self.model.n_states,):
            raise ValueError(
                f'values must have shape ({self.model.n_states},), got {values.shape}')
        p = self.model.params
        u = (self.model.state_rewards() + gamma * values).reshape(self.model.shape)
        # ps latches to 1 once every block of the partition is known.
        u[0] = np.where(self.model.all_known[:, None], u[1], u[0])
        # Each goal still open may be achieved in the block entered (few blocks per goal).
        for k in range(self.model.q):
            bit = 1 << (self.model.q - 1 - k)
            low = [g for g in range(self.model.n_goal_codes) if not g & bit]
            high = [g + bit for g in low]
            for cp, block in zip(*np.nonzero(self.model.goal_likelihood[k])):
                chance = p.goal_probability * self.model.goal_likelihood[k, cp, block]
                here = u[:, cp, :, :, :, block]
                here[:, low] += chance * (here[:, high] - here[:, low])
        # A fault-free robot gets a fault by the status of its block; a fault stays.
        fault_p = self.model.fault_by_status[self.model.status_at]
        u[..., 0] += fault_p * (u[..., 1] - u[..., 0])
        # The block entered, if unknown, is observed.
        self._fold_observation(u)
        return u

    def _action_values(self, u: NDArray[np.float64], a: int, out: NDArray[np.float64]) -> None:
        """Write Q(., a) into ``out`` (shape ``shape``) from the folded U, slice by slice."""
        cost = int(self.model.energy_cost[a])
        for cp in range(self.model.r):
            for block in range(self.model.x):
                cp2 = int(self.model.dest_partition[cp, block, a])
                block2 = int(self.model.dest_block[cp, block, a])
                for energy in range(self.model.levels):
                    energy2 = max(energy - cost, 0)
                    target = out[:, cp, :, energy, :, block]
                    if cp2 == cp:
                        target[...] = u[:, cp2, :, energy2, :, block2]
                    else:
                        # Crossing a door: ps and Bc restart (unknown) in the new partition.
                        entry = int(self.model.entry_codes[cp2])
                        target[...] = u[0, cp2, :, energy2, :, block2, entry][None, :, :, None]

    def _fold_observation(self, u: NDArray[np.float64]) -> None:
        """Replace, in place, U at an unknown block entered by its expectation over the status."""
        p = self.model.params
        o, h = p.observe_probability, p.hazard_prior
        lead = int(np.prod(self.model.shape[:5]))
        x = self.model.x
        for block in range(x):
            # Bc's digit for this block is the middle axis of (3**(j-1), 3, 3**(x-j)).
            digits = u.reshape(lead, x, 3 ** block, 3, 3 ** (x - 1 - block), 2)[:, block]
            digits[:, :, _UNKNOWN] = ((1.0 - o) * digits[:, :, _UNKNOWN]
                                      + (o * (1.0 - h)) * digits[:, :, _FRIENDLY]
                                      + (o * h) * digits[:, :, _HAZARDOUS])
