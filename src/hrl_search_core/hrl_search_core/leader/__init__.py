"""
The leader agent's MDP (section 3.1) as a package.

- :mod:`.model`: parameters, states, actions, the factors of Fig. 2, reward (3) and a
  reference transition; imports neither of the next two.
- :mod:`.kernel`: the tuned factored backup, reading the model's public attributes.
- :mod:`.sampler`: the 32-bit batch sampler, the same way.
- :mod:`.mdp`: :class:`LeaderMDP`, the model with both, which the rest of the core uses.
- :mod:`.lumped`: :class:`LumpedLeaderMDP`, the same model over multisets of agents
  (robots alike), for teams too large for the full encoding.
"""

from hrl_search_core.leader.lumped import LumpedLeaderMDP
from hrl_search_core.leader.mdp import LeaderMDP
from hrl_search_core.leader.model import (
    ActionKind, check_leader_size, LeaderAction, LeaderModelTooLarge, LeaderParams, LeaderState,
    MAX_LEADER_STATES)

LeaderTables = LeaderMDP | LumpedLeaderMDP
"""A leader MDP the policies solve and train tables for: the full encoding or the lumped one."""

__all__ = ['ActionKind', 'check_leader_size', 'LeaderAction', 'LeaderMDP', 'LeaderModelTooLarge',
           'LeaderParams', 'LeaderState', 'LeaderTables', 'LumpedLeaderMDP', 'MAX_LEADER_STATES']
