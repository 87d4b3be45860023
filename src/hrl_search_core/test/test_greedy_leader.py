"""The frontier leader: where it sends robots, its dwell, and a team of any size."""

from pathlib import Path

from hrl_search_core.building import load_building
from hrl_search_core.greedy_leader import GreedyLeader
from hrl_search_core.leader import LeaderModelTooLarge
from hrl_search_core.leader_extension import team_leader_mdp
from hrl_search_core.team import Team
from hrl_search_core.vocabulary import BlockStatus, Health, Reason
import pytest


def heard_team(building_file: Path | None = None, known: frozenset[int] = frozenset()
               ) -> Team:
    """Return a team with every robot heard at 0 s and the partitions ``known`` all seen."""
    building = load_building(building_file)
    team = Team(building)
    for name in building.robot_names:
        team.heartbeat(name, 0.0, Health.OK, 1.0, None)
    for block in building.blocks:
        if block[0] in known:
            team.block_report(block, BlockStatus.FRIENDLY, 0.9, False)
    return team


def test_it_sends_a_robot_to_the_unsearched_partition() -> None:
    team = heard_team(known=frozenset({1}))
    leader = GreedyLeader(team.building, 10.0)
    action, orders = leader.decide(team, 1.0)
    # Partition 1 is all known: its first robot goes to partition 2, the only open one.
    assert [(o.robot, o.partition, o.reason) for o in orders] == [
        ('member_1', 2, Reason.POLICY)]
    assert action == 0 * team.building.n_partitions + 2 - 1
    assert team.robots['member_1'].partition == 2, 'carried out on the team'
    _, orders = leader.decide(team, 2.0)
    assert [(o.robot, o.partition) for o in orders] == [('member_2', 2)]
    action, orders = leader.decide(team, 3.0)
    p, r = len(team.building.robots), team.building.n_partitions
    assert (action, orders) == (p * r + p, []), 'all in the open partition: no order'


def test_a_robot_keeps_its_order_for_the_dwell_also_one_adopted() -> None:
    team = heard_team(known=frozenset({1}))
    leader = GreedyLeader(team.building, 10.0)
    # member_1 kept the order a leader before this one gave it (adopted at 0.5 s) ...
    leader.keep(team, 'member_1', 0.5)
    _, orders = leader.decide(team, 1.0)
    assert [o.robot for o in orders] == ['member_2'], 'member_1 keeps its order'
    # ... and can be ordered again once its dwell is over.
    assert [o.robot for o in leader.decide(team, 10.5)[1]] == ['member_1']


def test_it_leads_a_team_too_large_for_the_leader_model() -> None:
    crowd = Path(__file__).parent / 'buildings' / 'crowd.yaml'
    team = heard_team(crowd, known=frozenset({1, 2, 3}))  # everything known but partition 4
    with pytest.raises(LeaderModelTooLarge):
        team_leader_mdp(team.building)
    leader = GreedyLeader(team.building, 10.0)
    ordered = [o.partition for t in range(1, 8) for o in leader.decide(team, float(t))[1]]
    assert ordered and set(ordered) == {4}
    assert all(robot.partition == 4 for robot in team.robots.values())
