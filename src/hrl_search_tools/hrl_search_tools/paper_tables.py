"""
The paper's Tables 2-9 as a command: ``python -m hrl_search_tools.paper_tables``.

For the 9 leader cases A-I (Tables 2-3) it prints the initial state, the
action and next state chosen by our MDP policy and by our Q-learning policy,
next to the paper's (Table 4 for the MDP, Table 5 and the bullet list after it
for Q-learning), and whether ours agrees; then the 6 member cases from
:mod:`hrl_search_tools.member_paper_cases`. The last line is one
JSON object with the counts.

What "agrees" means (``docs/paper_tables.md`` explains every disagreement):

- Q-learning: the paper names its action (bullet list); ours agrees when our
  greedy action has the same effect on (C, Sb) as the paper's action (so
  assigning an agent to the partition it is already in counts as NOOP).
- MDP: the paper gives only next states (Table 4), and five of them change
  two or three assignments at once, which no single action of eq. (2) can do.
  Ours agrees when our action is one of the single steps of the paper's change
  of (C, Sb) (an assignment ``c_i -> j`` or a standby ``sb_i 1 -> 0`` that
  Table 4 shows), or when the paper changes neither and ours does not either.
  Symmetric actions (agents 1 and 3 alike in the same partition) have equal
  Q: ours agrees when any action tied with our greedy one (``mdp.TIE_RTOL``)
  is such a step, and the tied actions are printed after ours.
- Next states are printed for reference but not compared: Table 4's goals
  go from achieved to unachieved and known partitions change status, which no
  reading of Fig. 2 allows (an achieved goal stays achieved).

Ours: ``LeaderMDP.for_building(load_building())`` with default ``LeaderParams``,
solved by value iteration at ``gamma = DEFAULT_GAMMA`` to 1e-6; Q-learning is
:func:`~hrl_search_core.learners.train_batch` started from the MDP's Q ("we have
only taken references from the MDP policy", section 4.2) with eq. (8)
bootstrapping on the MDP's V, epsilon 1 -> 0.1, seeded.
"""

from __future__ import annotations

import argparse
import json
import sys

from hrl_search_core.building import load_building
from hrl_search_core.leader import LeaderMDP, LeaderState
from hrl_search_core.learners import EpsilonSchedule, LearnerConfig, train_batch
from hrl_search_core.mdp import greedy_actions, tie_floor
from hrl_search_core.solvers import DEFAULT_GAMMA, value_iteration
from hrl_search_tools.member_paper_cases import member_cases
from hrl_search_tools.paper_case import CaseResult
import numpy as np


# Table 3 columns: agent state A, goal status G, assigned C, partition status B, standby Sb.
LEADER_INITIAL: dict[str, tuple[str, str, str, str, str]] = {
    'A': ('111', '00', '112', '00', '111'),
    'B': ('111', '01', '112', '00', '111'),
    'C': ('111', '11', '121', '00', '111'),
    'D': ('111', '00', '112', '01', '111'),
    'E': ('111', '01', '211', '01', '111'),
    'F': ('111', '11', '121', '01', '111'),
    'G': ('111', '00', '121', '20', '111'),
    'H': ('111', '01', '211', '20', '111'),
    'I': ('111', '11', '112', '20', '111'),
}
"""Table 3, same column order."""
LEADER_PAPER_MDP_NEXT: dict[str, tuple[str, str, str, str, str]] = {
    'A': ('111', '00', '121', '10', '111'),
    'B': ('111', '00', '112', '01', '111'),
    'C': ('111', '10', '112', '01', '111'),
    'D': ('111', '00', '121', '10', '111'),
    'E': ('111', '00', '122', '10', '111'),
    'F': ('111', '10', '112', '01', '111'),
    'G': ('111', '00', '121', '11', '111'),
    'H': ('111', '00', '121', '11', '111'),
    'I': ('111', '10', '112', '01', '111'),
}
"""Table 4, same column order."""
LEADER_PAPER_Q_NEXT: dict[str, tuple[str, str, str, str, str]] = {
    'A': ('111', '00', '212', '00', '111'),
    'B': ('111', '01', '112', '00', '011'),
    'C': ('111', '11', '121', '00', '011'),
    'D': ('111', '00', '212', '01', '111'),
    'E': ('111', '01', '211', '01', '011'),
    'F': ('111', '11', '121', '01', '011'),
    'G': ('111', '00', '221', '20', '111'),
    'H': ('111', '01', '211', '20', '011'),
    'I': ('111', '11', '112', '20', '011'),
}
"""Table 5 (its OCR is garbled; rows re-aligned with the bullet list), same column order."""
LEADER_PAPER_Q_ACTION: dict[str, int] = {
    'A': 2, 'B': 7, 'C': 7, 'D': 2, 'E': 7, 'F': 7, 'G': 2, 'H': 7, 'I': 7}
"""The bullet lists after Tables 4 and 5: paper action numbers (1-based)."""

Q_TRAINING = {'n_envs': 20_000, 'n_steps': 300, 'episode_length': 20, 'seed': 0}
"""Budget of the tables' Q-learning run (6 million updates)."""


def _state(cols: tuple[str, str, str, str, str]) -> LeaderState:
    working, goals, assigned, status, standby = cols
    return LeaderState.from_strings(working, status, assigned, goals, standby)


def _table3(state: LeaderState) -> str:
    def j(values: tuple[int, ...]) -> str:
        return ''.join(str(v) for v in values)

    return (f'A={j(state.working)} G={j(state.goals)} C={j(state.assigned)} '
            f'B={j(state.partition_status)} Sb={j(state.standby)}')


def _effect(state: LeaderState, action: int, mdp: LeaderMDP) -> tuple[tuple[int, ...], ...]:
    """Return the (C, Sb) an action sets, 1-based C."""
    after = mdp.after_action(state, action)
    return after.assigned, after.standby


def _steps_of_change(start: LeaderState, end: LeaderState, mdp: LeaderMDP) -> set[int]:
    """Single actions that are one step of the change start -> end of (C, Sb)."""
    here = (start.assigned, start.standby)
    if (end.assigned, end.standby) == here:
        return {a for a in range(mdp.n_actions) if _effect(start, a, mdp) == here}
    steps = set()
    for i in range(mdp.n_agents):
        if end.assigned[i] != start.assigned[i]:
            steps.add(int(mdp.assign_actions[i, end.assigned[i] - 1]))
        if start.standby[i] == 1 and end.standby[i] == 0:
            steps.add(int(mdp.standby_actions[i]))
    return steps


def _name(mdp: LeaderMDP, state: LeaderState, action: int) -> str:
    same = _effect(state, action, mdp) == (state.assigned, state.standby)
    return mdp.action_name(action) + (' (no change)' if same and action != mdp.noop else '')


def _most_likely_next(mdp: LeaderMDP, index: int, action: int) -> LeaderState:
    outcomes = mdp.transition(mdp.decode(index), action)
    return max(outcomes, key=lambda outcome: outcome[1])[0]


def leader_cases(seed: int = Q_TRAINING['seed']) -> list[CaseResult]:
    """
    Run the 9 leader cases A-I of Tables 2-5 on our models.

    :param seed: seed of the Q-learning run.
    :return: one result per case, in order A-I.
    """
    mdp = LeaderMDP.for_building(load_building())
    solution = value_iteration(mdp, DEFAULT_GAMMA, tol=1e-6)
    config = LearnerConfig(alpha=0.1, gamma=DEFAULT_GAMMA, rule='eq8',
                           epsilon=EpsilonSchedule(1.0, 0.1, Q_TRAINING['n_steps'] // 2))
    learned = train_batch(mdp, config, n_envs=Q_TRAINING['n_envs'],
                          n_steps=Q_TRAINING['n_steps'],
                          episode_length=Q_TRAINING['episode_length'],
                          rng=np.random.default_rng(seed), values=solution.values,
                          q_init=solution.q)
    q_policy = greedy_actions(learned.q)
    assert solution.q is not None
    results = []
    for case, cols in LEADER_INITIAL.items():
        start = _state(cols)
        index = mdp.encode(start)
        ours_mdp, ours_q = int(solution.policy[index]), int(q_policy[index])
        paper_mdp_next = _state(LEADER_PAPER_MDP_NEXT[case])
        mdp_steps = _steps_of_change(start, paper_mdp_next, mdp)
        paper_q = LEADER_PAPER_Q_ACTION[case] - 1
        q_here = solution.q[index]
        optimal = {int(a) for a in np.flatnonzero(q_here >= tie_floor(np.asarray(q_here.max())))}
        agree_mdp = bool(optimal & mdp_steps)
        ties = sorted(optimal - {ours_mdp})
        agree_q = _effect(start, ours_q, mdp) == _effect(start, paper_q, mdp)
        n_changed = sum(x != y for x, y in zip(start.assigned, paper_mdp_next.assigned))
        note = f'Table 4 changes {n_changed} assignments at once' if n_changed > 1 else ''
        results.append(CaseResult(
            model='leader', case=case, initial=_table3(start),
            paper_mdp_action=(mdp.action_name(mdp.noop) + ' (or equivalent)'
                              if mdp.noop in mdp_steps else
                              ' or '.join(mdp.action_name(a) for a in sorted(mdp_steps))),
            paper_mdp_next=_table3(paper_mdp_next),
            mdp_action=_name(mdp, start, ours_mdp) + (
                f' (ties {", ".join(str(a + 1) for a in ties)})' if ties else ''),
            mdp_next=_table3(_most_likely_next(mdp, index, ours_mdp)),
            agree_mdp=agree_mdp, paper_q_action=mdp.action_name(paper_q),
            paper_q_next=_table3(_state(LEADER_PAPER_Q_NEXT[case])),
            q_action=_name(mdp, start, ours_q),
            q_next=_table3(_most_likely_next(mdp, index, ours_q)), agree_q=agree_q, note=note))
    return results


def member_results() -> list[CaseResult]:
    """
    Return the six member cases of :mod:`hrl_search_tools.member_paper_cases`.

    :return: one row per case, A-F.
    """
    return member_cases()


def summarise(leader: list[CaseResult], member: list[CaseResult]) -> dict[str, int]:
    """
    Count cases and agreements.

    :param leader: leader case results.
    :param member: member case results.
    :return: the JSON summary of the command's last line.
    """
    return {
        'leader_cases': len(leader),
        'leader_agree_mdp': sum(c.agree_mdp for c in leader),
        'leader_agree_q': sum(c.agree_q for c in leader),
        'member_cases': len(member),
        'member_agree_mdp': sum(c.agree_mdp for c in member),
        'member_agree_q': sum(c.agree_q for c in member),
    }


def _print_case(result: CaseResult) -> None:
    yes = {True: 'agrees', False: 'DIFFERS'}
    print(f'{result.model} case {result.case}: {result.initial}')
    print(f'  MDP   paper: {result.paper_mdp_action:<40} -> {result.paper_mdp_next}')
    print(f'        ours:  {result.mdp_action:<40} -> {result.mdp_next}   '
          f'[{yes[result.agree_mdp]}]')
    print(f'  Q     paper: {result.paper_q_action:<40} -> {result.paper_q_next}')
    print(f'        ours:  {result.q_action:<40} -> {result.q_next}   '
          f'[{yes[result.agree_q]}]')
    if result.note:
        print(f'  note: {result.note}')


def main(argv: list[str] | None = None) -> int:
    """
    Print the leader and member cases and, last, the JSON summary.

    :param argv: command-line arguments; only ``-h``/``--help``.
    :return: exit status 0.
    """
    argparse.ArgumentParser(
        prog='paper_tables.sh',
        description="Print the paper's Tables 2-9 next to ours: for the 9 leader and 6 member "
                    'cases, the initial state, the action and next state by the MDP policy '
                    'and by the Q-learning policy, and whether ours agrees (explained in '
                    'docs/paper_tables.md). The last line is one JSON object.').parse_args(
        sys.argv[1:] if argv is None else argv)
    leader = leader_cases()
    print('Leader cases (Tables 2-5); states as Table 3: A G C B Sb')
    for result in leader:
        _print_case(result)
    member = member_results()
    print(f'Member cases (Tables 6-9): {len(member)}')
    for result in member:
        _print_case(result)
    print(json.dumps(summarise(leader, member)))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
