"""Pin the agreement of our policies with the paper's Tables 4-5 and 8-9 (docs/paper_tables.md)."""

import json
from pathlib import Path
import subprocess
import sys

from hrl_search_tools import paper_tables
import pytest


@pytest.fixture(scope='module')
def leader():
    return paper_tables.leader_cases()


def test_leader_agreement_pinned(leader):
    summary = paper_tables.summarise(leader, [])
    assert summary['leader_cases'] == 9
    assert summary['leader_agree_mdp'] == 5
    assert summary['leader_agree_q'] == 3
    assert [c.case for c in leader if c.agree_mdp] == ['A', 'D', 'E', 'F', 'H']
    assert [c.case for c in leader if c.agree_q] == ['A', 'B', 'I']
    # F: agents 1 and 3 share partition 1, so sending either to partition 2 ties; ours
    # names the lower (paper's 2) and agrees through the tie with Table 4's 6.
    case_f = next(c for c in leader if c.case == 'F')
    assert case_f.mdp_action.startswith('2:') and case_f.mdp_action.endswith('(ties 6)')


def test_paper_q_actions_match_table5(leader):
    # The bullet lists and Table 5 tell one story: its next (C, Sb) is the bullet's action.
    for case in leader:
        assert case.paper_q_action.split(':')[0] == str(
            paper_tables.LEADER_PAPER_Q_ACTION[case.case])


@pytest.fixture(scope='module')
def member():
    # Solves the member MDP once per test session (a few seconds cold, cached in
    # $XDG_CACHE_HOME, see conftest.py), then Q-learning from it with seed 0.
    return paper_tables.member_results()


def test_member_agreement_pinned(member):
    summary = paper_tables.summarise([], member)
    assert summary['member_cases'] == 6
    assert summary['member_agree_mdp'] == 2
    assert summary['member_agree_q'] == 3
    assert [c.case for c in member if c.agree_mdp] == ['D', 'E']
    assert [c.case for c in member if c.agree_q] == ['B', 'C', 'E']


PINNED_OUTPUT = Path(__file__).with_name('paper_tables_output.txt')
"""The command's whole output, recorded before the core was split into its packages
(issue 9); a change of it is a change of behaviour, to be explained and re-recorded."""


def test_cli_last_line_is_json():
    done = subprocess.run([sys.executable, '-m', 'hrl_search_tools.paper_tables'],
                          capture_output=True, text=True, check=True, timeout=120)
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    for key in ('leader_cases', 'leader_agree_mdp', 'leader_agree_q', 'member_cases',
                'member_agree_mdp', 'member_agree_q'):
        assert key in summary
    assert (summary['leader_agree_mdp'], summary['leader_agree_q']) == (5, 3)
    assert (summary['member_agree_mdp'], summary['member_agree_q']) == (2, 3)
    assert done.stdout == PINNED_OUTPUT.read_text()
