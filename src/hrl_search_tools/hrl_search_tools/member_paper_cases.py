"""
The paper's six member cases A-F (Tables 6-9) run on our member MDP.

For each case: the initial state of Table 7; the MDP policy (value iteration
on :class:`MemberMDP`) and the Q-learning policy (eq. 7, :func:`train_batch`)
from it; next to the paper's Table 8 (after the MDP policy), Table 9 (after
Q-learning) and the learning bullet list of section 4.3.

How ours is compared (see ``docs/paper_tables.md``, section "Member cases"):

- Table 8 is read as where the MDP policy *takes* the robot, over several moves
  (the prose: "moves from block 4 to block 7", Fig. 10: "moves to block 7
  moving from block 4 and 6"; no single move of Fig. 3 leads from block 1 to
  block 7). Ours is rolled out greedily on the most likely outcome of each step
  until it stays or repeats; the case agrees when the partition and block it
  rests in are Table 8's.
- Table 9 and the bullet list are one step of the Q-learning policy; the case
  agrees when our step reaches Table 9's partition and block (a move into a
  wall then counts as the bullet's "takes no action"); the actions are shown
  side by side.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import logging
from pathlib import Path
from typing import Any

from hrl_search_core.building import Building, load_building
from hrl_search_core.learners import EpsilonSchedule
from hrl_search_core.learners import LearnerConfig
from hrl_search_core.learners import train_batch
from hrl_search_core.member import MemberMDP
from hrl_search_core.member import MemberParams
from hrl_search_core.member import MemberState
from hrl_search_core.member_agent import preferred_action
from hrl_search_core.member_agent import STAY
from hrl_search_core.policy_cache import default_cache_dir, member_values
from hrl_search_core.solvers import DEFAULT_GAMMA
from hrl_search_tools.paper_case import CaseResult
import numpy as np
from numpy.typing import NDArray

_LOG = logging.getLogger(__name__)

ACTION_NAMES = ('Left', 'Right', 'Straight', 'Back', 'Stay')
"""Names of actions 0..4 (paper's 1..5)."""


@dataclass(frozen=True)
class PaperMemberCase:
    """One member case as printed in the paper."""

    case: str
    """Case id, A-F."""
    initial: str
    """Table 7 row: ps cp G energy cs block Bc f."""
    after_mdp: str
    """Table 8 row (after the MDP policy)."""
    after_q: str
    """Table 9 row (after Q-learning)."""
    q_action: int
    """Paper's action number 1..5 of the bullet list (Stay for 'takes no action')."""
    q_bullet: str
    """The bullet, verbatim."""


PAPER_MEMBER_CASES: tuple[PaperMemberCase, ...] = (
    PaperMemberCase('A', '0 1 00 0 0 1 1111211 1', '0 1 00 2 2 7 1111211 1',
                    '0 1 00 0 0 2 1111211 1', 2,
                    'Takes action move right, hence moves the agent to block 2 of partition 1.'),
    PaperMemberCase('B', '0 1 00 0 0 3 1121211 1', '0 1 00 2 2 7 1121211 1',
                    '0 1 00 0 0 4 1121211 1', 2,
                    'Takes action move right, hence moves the agent to block 4 of partition 1 '
                    'because block 3 is hazardous.'),
    PaperMemberCase('C', '0 1 10 0 1 4 2111221 0', '0 1 00 2 2 7 2111221 0',
                    '0 1 10 0 1 4 2111221 0', 5,
                    'Takes no action because block is friendly and one of the goals is '
                    'completed.'),
    PaperMemberCase('D', '0 1 01 1 1 7 2221212 1', '0 1 00 2 2 6 2221212 1',
                    '0 2 01 1 1 7 0000001 1', 2,
                    'Takes action no. 2 and moves to partition number 2 because block 7 of '
                    'current partition is hazardous.'),
    PaperMemberCase('E', '0 1 00 0 0 1 1121220 0', '0 1 00 2 2 7 1121220 0',
                    '0 1 00 0 0 2 1121220 0', 2,
                    'Takes action no. 2 and moves to second block just for the sake of goals.'),
    PaperMemberCase('F', '1 2 11 2 0 7 2222212 0', '1 1 10 2 1 6 2222212 0',
                    '1 2 11 2 0 6 2222212 0', 3,
                    'Takes action no. 3 to take agent to block number 6 of same partition.'),
)
"""Tables 7, 8, 9 and the learning bullet list of section 4.3, transcribed."""


@dataclass(frozen=True)
class MemberCase:
    """One member case, ours next to the paper's."""

    paper: PaperMemberCase
    """The paper's rows."""
    mdp_action: int
    """Our MDP policy's first action, paper numbering 1..5."""
    mdp_next: str
    """Most likely state after that action (Table 7-9 row format)."""
    mdp_path: tuple[str, ...]
    """Blocks ``partition.block`` visited by the greedy rollout, start first."""
    mdp_rest: str
    """State the rollout rests in (where the policy stays or repeats)."""
    q_action: int
    """Our Q-learning policy's action, paper numbering 1..5."""
    q_next: str
    """Most likely state after it."""
    agree_mdp: bool
    """Rollout rests in Table 8's partition and block."""
    agree_q: bool
    """Our Q-learning step reaches Table 9's partition and block (a bump into a wall = Stay)."""


def _most_likely(mdp: MemberMDP, state: MemberState, action: int) -> MemberState:
    return max(mdp.transition(state, action), key=lambda outcome: outcome[1])[0]


def rollout(mdp: MemberMDP, q: NDArray[np.float64], state: MemberState,
            max_steps: int = 20) -> tuple[list[MemberState], list[int]]:
    """
    Follow the greedy policy on the most likely outcome until it stays or repeats.

    :param mdp: the model.
    :param q: Q, shape (S, 5).
    :param state: start.
    :param max_steps: cap on moves.
    :return: (states visited, start first; actions taken, 0..4).
    """
    states, actions = [state], []
    for _ in range(max_steps):
        action = preferred_action(q[mdp.encode(states[-1])])
        actions.append(action)
        if action == STAY:
            break
        nxt = _most_likely(mdp, states[-1], action)
        if nxt in states:
            states.append(nxt)
            break
        states.append(nxt)
    return states, actions


def paper_goal_likelihood(building: Building) -> tuple[tuple[tuple[float, ...], ...], ...]:
    """
    Return the paper's member goal likelihood: goal k certain at survivor k's block (Fig. 5).

    The paper's member cases (Tables 7-9) are set in its own model, where each goal has
    its place; the live team's members read the building's goal priors instead
    (``MemberParams.goal_likelihood = None``).

    :param building: the building (its true survivors: for reproducing the paper only).
    :return: nested tuples of shape (q, r, x) for ``MemberParams.goal_likelihood``.
    """
    return tuple(
        tuple(tuple(1.0 if (p, b) == survivor else 0.0
                    for b in range(1, building.blocks_per_partition + 1))
              for p in range(1, building.n_partitions + 1))
        for survivor in building.survivors)


def member_case_details(params: MemberParams | None = None, gamma: float = DEFAULT_GAMMA,
                        cache_dir: Path | None = None, seed: int = 0,
                        q_steps: int = 2000, q_envs: int = 600) -> list[MemberCase]:
    """
    Run the six member cases on the paper's building.

    :param params: model parameters; the defaults of :class:`MemberParams` if None.
    :param gamma: discount factor for value iteration and Q-learning.
    :param cache_dir: cache for the value-iteration solution (about 40 s to solve).
    :param seed: seed of the Q-learning run.
    :param q_steps: batch steps of Q-learning (episodes of 20 steps from the six starts),
        starting from the MDP's Q.
    :param q_envs: episodes stepped together.
    :return: one :class:`MemberCase` per case, A-F.
    """
    building = load_building()
    params = params if params is not None else MemberParams()
    if params.goal_likelihood is None:
        params = replace(params, goal_likelihood=paper_goal_likelihood(building))
    mdp = MemberMDP(building, params)
    values, _ = member_values(mdp, gamma, cache_dir=cache_dir)
    q_mdp = mdp.q_backup(values, gamma)
    starts = np.array([mdp.encode(MemberState.from_paper_row(c.initial))
                       for c in PAPER_MEMBER_CASES], dtype=np.int64)
    # Q starts from the MDP solution ("we have only taken references from the MDP
    # policy", section 4.2) and learns eq. (7) on episodes sampled from the model.
    config = LearnerConfig(alpha=0.05, gamma=gamma, rule='eq7',
                           epsilon=EpsilonSchedule(1.0, 0.05, q_steps // 2))
    learned = train_batch(mdp, config, n_envs=q_envs, n_steps=q_steps,
                          rng=np.random.default_rng(seed), episode_length=20,
                          q_init=np.ascontiguousarray(q_mdp), start_states=starts).q
    results = []
    for paper in PAPER_MEMBER_CASES:
        start = MemberState.from_paper_row(paper.initial)
        states, actions = rollout(mdp, q_mdp, start)
        rest = states[-1]
        expected = MemberState.from_paper_row(paper.after_mdp)
        q_action = preferred_action(learned[mdp.encode(start)])
        q_next = _most_likely(mdp, start, q_action)
        paper_q = MemberState.from_paper_row(paper.after_q)
        results.append(MemberCase(
            paper=paper,
            mdp_action=actions[0] + 1,
            mdp_next=_most_likely(mdp, start, actions[0]).paper_row(),
            mdp_path=tuple(f'{s.partition}.{s.block}' for s in states),
            mdp_rest=rest.paper_row(),
            q_action=q_action + 1,
            q_next=q_next.paper_row(),
            agree_mdp=(rest.partition, rest.block) == (expected.partition, expected.block),
            agree_q=(q_next.partition, q_next.block) == (paper_q.partition, paper_q.block)))
    return results


def member_cases(**kwargs: Any) -> list[CaseResult]:
    """
    Return the six member cases as :class:`~hrl_search_tools.paper_case.CaseResult` rows.

    :param kwargs: passed to :func:`member_case_details`; the value-iteration
        solution is cached in :func:`default_cache_dir` unless ``cache_dir`` is given.
    :return: one row per case, A-F.
    """
    kwargs.setdefault('cache_dir', default_cache_dir())
    return [CaseResult(**_case_fields(case)) for case in member_case_details(**kwargs)]


def _case_fields(case: MemberCase) -> dict[str, Any]:
    p = case.paper
    rest = MemberState.from_paper_row(case.mdp_rest)
    paper_rest = MemberState.from_paper_row(p.after_mdp)
    note = (f'MDP compared by where the rollout rests: {" -> ".join(case.mdp_path)}'
            f' (paper: {paper_rest.partition}.{paper_rest.block}); ours rests in '
            f'{rest.partition}.{rest.block}. {NOTES[p.case]}')
    return {
        'model': 'member', 'case': p.case, 'initial': p.initial,
        'paper_mdp_action': f'moves to {paper_rest.partition}.{paper_rest.block}',
        'paper_mdp_next': p.after_mdp,
        'mdp_action': f'{case.mdp_action} ({ACTION_NAMES[case.mdp_action - 1]})',
        'mdp_next': case.mdp_next, 'agree_mdp': case.agree_mdp,
        'paper_q_action': f'{p.q_action} ({ACTION_NAMES[p.q_action - 1]})',
        'paper_q_next': p.after_q,
        'q_action': f'{case.q_action} ({ACTION_NAMES[case.q_action - 1]})',
        'q_next': case.q_next, 'agree_q': case.agree_q, 'note': note,
    }


NOTES: dict[str, str] = {
    'A': 'Faulted, every block known (Bc 1111211), energy at 0: no action changes eq. (6), '
         'all five tie exactly and ties go to Stay; ours stays (MDP and Q). Neither block 7 '
         '(Table 8) nor block 2 (Table 9, "for a non-hazardous block", but block 1 is '
         'friendly) is better under eq. (6).',
    'B': 'Faulted, in hazardous block 3, every block known: Right (to 4) and Straight (to 1) '
         'tie; ours takes Right, as the bullet list and Table 9. Going on to 7 gains nothing '
         '(prose: "it does not matter to which block agent moves"), so ours rests in 1.4.',
    'C': 'Fault-free, every block known, a companion in partition 1: block 7 gains nothing '
         'and every way to it passes hazardous 5 or 6; crossing the door would earn r2 but '
         'reset Bc (r1 falls from 12 to 1 x alpha_1). Ours stays, as the bullet list; its '
         'Q-learning takes Right into the wall, an exact tie with Stay.',
    'D': 'Faulted, in hazardous 1.7, companion in partition 1: ours goes Straight to '
         'friendly 1.6 and stays, as Table 8. Crossing to 2.7 (bullet list, Table 9) '
         'earns r2 = 100 a step but resets Bc: r1 falls from 12 to 1 x alpha_1 = 200 until '
         'partition 2 is explored again (Q 17618 against 25000). Our Q-learning goes '
         'Straight too.',
    'E': 'Fault-free, block 7 unknown (Bc 1121220; the prose calls it friendly): knowing it '
         'adds alpha_1, and beta_1 x alpha_1 for ps, every step after, worth one step in '
         'hazardous 6 (the way by 3 and 5 passes two); ours goes 1.2, 1.4, 1.6 to 1.7, '
         'as Table 8. Its first step, Right to 1.2, is that of the bullet and Table 9.',
    'F': 'Fault-free in hazardous 2.7, only 2.6 friendly: Straight reaches hazardous 2.5 '
         '(Fig. 3; the bullet says 2.6), then Right reaches 2.6, where ours stays: the block '
         'of the bullet, Table 9 and the prose of Table 8, but Table 8 puts it in partition 1. '
         'Crossing to 1.7 (Fig. 13) would reset Bc (r1 from 12 to 1 x alpha_1). Q: the same '
         'Straight, to 2.5.',
}
"""Per case, why ours agrees or differs (see docs/paper_tables.md)."""
