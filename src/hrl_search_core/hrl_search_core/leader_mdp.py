"""
The leader MDP's first import path, kept so that existing imports work.

``from hrl_search_core.leader_mdp import LeaderMDP`` is the same as importing from the
package :mod:`hrl_search_core.leader`, where the code is.
"""

from hrl_search_core.leader import ActionKind, LeaderAction, LeaderMDP, LeaderParams, LeaderState

__all__ = ['ActionKind', 'LeaderAction', 'LeaderMDP', 'LeaderParams', 'LeaderState']
