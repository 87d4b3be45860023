"""
The member agent's MDP (section 3.2) as a package.

- :mod:`.model`: parameters, states, reward (6) and a reference transition (Fig. 4);
  imports neither of the next two.
- :mod:`.kernel`: the vectorised backup, reading the model's public attributes.
- :mod:`.sampler`: the batch sampler, the same way.
- :mod:`.mdp`: :class:`MemberMDP`, the model with both, which the rest of the core uses.
"""

from hrl_search_core.member.mdp import MemberMDP
from hrl_search_core.member.model import (
    MAX_MEMBER_STATES, MemberModelTooLarge, MemberParams, MemberState)

__all__ = ['MAX_MEMBER_STATES', 'MemberMDP', 'MemberModelTooLarge', 'MemberParams',
           'MemberState']
