"""
One of the paper's cases, ours next to the paper's: the row both case tables print.

Its own module so that :mod:`hrl_search_tools.paper_tables` (the leader cases and the
command) and :mod:`hrl_search_tools.member_paper_cases` both import it, and neither the
other.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CaseResult:
    """One paper case, ours next to the paper's, for the leader or a member."""

    model: str
    """``'leader'`` or ``'member'``."""
    case: str
    """Case letter, A-I for the leader, A-F for members."""
    initial: str
    """Initial state as printed (Tables 3 / 7)."""
    paper_mdp_action: str
    """The paper's MDP action (stated or inferred from its next state)."""
    paper_mdp_next: str
    """The paper's next state after the MDP policy (Tables 4 / 8)."""
    mdp_action: str
    """Our MDP policy's action, paper numbering."""
    mdp_next: str
    """Our most likely next state after that action."""
    agree_mdp: bool
    """Whether our MDP action agrees with the paper's (see the module docstring)."""
    paper_q_action: str
    """The paper's Q-learning action (bullet lists)."""
    paper_q_next: str
    """The paper's next state after Q-learning (Tables 5 / 9)."""
    q_action: str
    """Our Q-learning policy's action, paper numbering."""
    q_next: str
    """Our most likely next state after that action."""
    agree_q: bool
    """Whether our Q-learning action agrees with the paper's."""
    note: str = ''
    """Why ours differs, or what the comparison assumes."""
