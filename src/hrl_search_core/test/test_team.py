"""The leader's bookkeeping: failure by timeout, fault and low fuel; recovery; B and G."""

import math

from hrl_search_core.building import load_building
from hrl_search_core.team import order_source, Team, TeamConfig
from hrl_search_core.vocabulary import BlockStatus, Health, Reason, RobotMode
import pytest

BUILDING = load_building()


def heard_team(now_s: float = 0.0) -> Team:
    team = Team(BUILDING, TeamConfig(heartbeat_timeout_s=2.0))
    for robot in BUILDING.robots:
        order = team.heartbeat(robot.name, now_s, Health.OK, 1.0, robot.start)
        assert order is not None and order.reason is Reason.INITIAL and not order.standby
    return team


def test_robots_start_in_their_start_partitions() -> None:
    team = Team(BUILDING)
    assert [r.partition for r in team.robots.values()] == [1, 1, 2]
    assert all(r.mode is RobotMode.UNKNOWN for r in team.robots.values())


def test_silence_for_the_timeout_fails_a_robot_once() -> None:
    team = heard_team()
    team.heartbeat('member_1', 1.0, Health.OK, 1.0, (1, 1))
    team.heartbeat('member_3', 1.0, Health.OK, 1.0, (2, 1))
    assert team.check_timeouts(1.9) == []
    orders = team.check_timeouts(2.0)
    assert [(o.robot, o.standby, o.reason) for o in orders] == [
        ('member_2', True, Reason.HEARTBEAT_LOST)]
    assert orders[0].detail == 'no heartbeat for 2.0 s'
    assert team.robots['member_2'].failed and team.robots['member_2'].mode is RobotMode.STANDBY
    assert team.check_timeouts(2.5) == []


def test_a_failed_robot_heard_again_recovers() -> None:
    team = heard_team()
    team.check_timeouts(5.0)
    order = team.heartbeat('member_2', 5.5, Health.OK, 0.5, (1, 2))
    assert order is not None and order.reason is Reason.RECOVERED and not order.standby
    assert not team.robots['member_2'].failed


@pytest.mark.parametrize('health, reason', [(Health.FAULT, Reason.FAULT),
                                            (Health.LOW_FUEL, Reason.LOW_FUEL)])
def test_fault_or_low_fuel_puts_a_robot_on_standby(health: Health, reason: Reason) -> None:
    team = heard_team()
    order = team.heartbeat('member_1', 0.5, health, 0.05, (1, 1))
    assert order is not None and order.standby and order.reason is reason
    assert team.heartbeat('member_1', 1.0, health, 0.05, (1, 1)) is None


def test_block_reports_set_partition_status_and_goals() -> None:
    team = heard_team()
    assert team.partition_status == [BlockStatus.UNKNOWN] * 2
    assert team.block_report((2, 2), BlockStatus.FRIENDLY, 0.9, False)
    assert team.partition_status == [BlockStatus.UNKNOWN, BlockStatus.FRIENDLY]
    assert team.block_report((1, 3), BlockStatus.HAZARDOUS, 0.9, False)
    assert team.block_report((1, 4), BlockStatus.FRIENDLY, 0.9, False)
    assert team.partition_status == [BlockStatus.HAZARDOUS, BlockStatus.FRIENDLY]
    assert not team.block_report((1, 5), BlockStatus.HAZARDOUS, 0.2, False)  # low confidence
    assert team.goal_achieved == [False, False]
    assert team.block_report((2, 4), BlockStatus.FRIENDLY, 0.9, True)
    assert not team.block_report((2, 4), BlockStatus.FRIENDLY, 0.9, True)  # same survivor
    assert team.goal_achieved == [True, False]


def test_unknown_block_and_bad_config_are_refused() -> None:
    with pytest.raises(KeyError):
        heard_team().block_report((3, 1), BlockStatus.FRIENDLY, 1.0, False)
    with pytest.raises(ValueError, match='heartbeat_timeout_s'):
        TeamConfig(heartbeat_timeout_s=0.0)
    assert math.isnan(Team(BUILDING).robots['member_1'].energy)


def test_goals_are_achieved_by_place_not_by_order() -> None:
    # paper.yaml: goal 1 is likely in partition 2, goal 2 in partition 1. The survivor
    # listed second (1.6) found first achieves goal 2, the one its partition holds.
    team = heard_team()
    assert team.block_report((1, 6), BlockStatus.FRIENDLY, 0.9, True)
    assert team.goal_achieved == [False, True]
    assert team.block_report((2, 4), BlockStatus.FRIENDLY, 0.9, True)
    assert team.goal_achieved == [True, True]
    team.block_report((2, 2), BlockStatus.FRIENDLY, 0.9, True)  # no goal left to achieve
    assert team.survivors_seen == [(1, 6), (2, 4)]


def test_a_second_survivor_where_the_first_goal_was_likely_takes_the_next_goal() -> None:
    team = heard_team()
    team.block_report((1, 6), BlockStatus.FRIENDLY, 0.9, True)
    team.block_report((1, 2), BlockStatus.FRIENDLY, 0.9, True)  # goal 2 done: goal 1 is left
    assert team.goal_achieved == [True, True]


def test_every_order_names_its_source() -> None:
    assert order_source(Reason.POLICY) == 'policy'
    assert order_source(Reason.HEARTBEAT_LOST) == 'rule-heartbeat'
    assert order_source(Reason.FAULT) == 'rule-fault'
    assert order_source(Reason.LOW_FUEL) == 'rule-low-fuel'
    assert order_source(Reason.RECOVERED) == 'rule-recovered'
    assert order_source(int(Reason.INITIAL)) == 'rule-initial'
    assert order_source(99) == 'unknown'


def test_a_lost_robot_is_not_replaced_by_a_rule() -> None:
    # Reassignment is the policy's (leader_extension's goal cover), not the team's.
    team = heard_team()
    team.heartbeat('member_1', 1.0, Health.OK, 1.0, (1, 1))
    team.heartbeat('member_2', 1.0, Health.OK, 1.0, (1, 2))
    [lost] = team.check_timeouts(2.5)
    assert lost.robot == 'member_3' and lost.reason is Reason.HEARTBEAT_LOST
    assert [r.partition for r in team.robots.values()] == [1, 1, 2]
    assert not hasattr(team, 'cover_orphans')


def test_a_restarted_leader_adopts_reported_assignments_without_orders() -> None:
    team = Team(BUILDING, TeamConfig(heartbeat_timeout_s=2.0))
    assert team.adopt('member_1', 2, standby=False)
    assert team.heartbeat('member_1', 5.0, Health.OK, 0.9, (2, 1)) is None
    assert team.robots['member_1'].partition == 2
    assert team.robots['member_1'].mode is RobotMode.WORKING
    assert team.adopt('member_2', 1, standby=True)
    assert team.heartbeat('member_2', 5.0, Health.OK, 0.9, (1, 2)) is None
    assert team.robots['member_2'].mode is RobotMode.STANDBY
    assert not team.adopt('member_1', 1, standby=False)  # heard already: the leader decides
    assert not team.adopt('member_3', 0, standby=False)  # no assignment yet: a fresh start
    assert not team.adopt('member_3', 3, standby=False)  # no partition 3 in this building
    order = team.heartbeat('member_3', 5.0, Health.OK, 0.9, (2, 1))
    assert order is not None and order.reason is Reason.INITIAL and order.partition == 2


def test_an_adopted_robot_reporting_a_fault_is_put_on_standby() -> None:
    team = Team(BUILDING)
    assert team.adopt('member_1', 2, standby=False)
    order = team.heartbeat('member_1', 1.0, Health.FAULT, 0.9, (2, 1))
    assert order is not None and order.standby and order.reason is Reason.FAULT
    assert order.partition == 2
