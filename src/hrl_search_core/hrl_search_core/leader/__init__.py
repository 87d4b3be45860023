"""
The leader agent's MDP (section 3.1) as a package.

- :mod:`.model`: parameters, states, actions, the factors of Fig. 2, reward (3) and a
  reference transition; imports neither of the next two.
- :mod:`.kernel`: the tuned factored backup, reading the model's public attributes.
- :mod:`.sampler`: the 32-bit batch sampler, the same way.
- :mod:`.mdp`: :class:`LeaderMDP`, the model with both, which the rest of the core uses.
"""

from hrl_search_core.leader.mdp import LeaderMDP
from hrl_search_core.leader.model import (
    ActionKind, check_leader_size, LeaderAction, LeaderModelTooLarge, LeaderParams, LeaderState,
    MAX_LEADER_STATES)

__all__ = ['ActionKind', 'check_leader_size', 'LeaderAction', 'LeaderMDP',
           'LeaderModelTooLarge', 'LeaderParams', 'LeaderState', 'MAX_LEADER_STATES']
