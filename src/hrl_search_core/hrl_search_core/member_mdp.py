"""
The member MDP's first import path, kept so that existing imports work.

``from hrl_search_core.member_mdp import MemberMDP`` is the same as importing from the
package :mod:`hrl_search_core.member`, where the code is.
"""

from hrl_search_core.member import MemberMDP, MemberParams, MemberState

__all__ = ['MemberMDP', 'MemberParams', 'MemberState']
