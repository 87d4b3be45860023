"""
Convert between hrl_search_msgs and the pure types of hrl_search_core.team, checking input.

Every ``parse_*`` function checks one received message and raises
:class:`~hrl_search_ros.validation.MalformedMessage` naming the first bad field; the node
drops that message, counts it and carries on.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from builtin_interfaces.msg import Time
from hrl_search_core.building import BlockId, Building
from hrl_search_core.team import Order, Team
from hrl_search_core.vocabulary import Health, RobotMode
from hrl_search_msgs.msg import Assignment, Heartbeat
from hrl_search_msgs.msg import RobotState, TeamState
from hrl_search_ros.block_reports import check_position, check_robot
from hrl_search_ros.stamps import seconds_to_time
from hrl_search_ros.validation import check_stamp, MalformedMessage
from std_msgs.msg import Header


@dataclass(frozen=True)
class HeartbeatReport:
    """What a checked heartbeat says."""

    health: Health
    energy: float
    """Charge [0, 1]; NaN if the robot has not read its battery yet."""
    position: BlockId | None
    assigned_partition: int
    """The partition the robot was last ordered to, 1-based; 0 = none yet."""
    standby: bool
    sequence: int
    stamp_s: float


def parse_heartbeat(message: Heartbeat, building: Building, topic_robot: str, now_s: float,
                    max_age_s: float, previous: tuple[int, float] | None = None
                    ) -> HeartbeatReport:
    """
    Check a heartbeat and return what it says.

    :param topic_robot: robot whose topic the message came on; must match robot_name.
    :param now_s: the leader's clock [s, sim time].
    :param max_age_s: the oldest a heartbeat may be (the heartbeat timeout) [s].
    :param previous: (sequence, stamp) of the robot's last accepted heartbeat; a heartbeat
        with an older or equal sequence and stamp is a duplicate or a replay. A restarted
        member starts again at sequence 0 with a newer stamp and is accepted.
    :raises MalformedMessage: naming the first field that is out of range.
    """
    check_robot(message.robot_name, topic_robot)
    try:
        health = Health(message.health)
    except ValueError:
        raise MalformedMessage('health', f'{message.health} is not a HEALTH_* value') from None
    if message.fault > Heartbeat.FAULT_OTHER:
        raise MalformedMessage('fault', f'{message.fault} is not a FAULT_* value')
    if message.mode not in (Heartbeat.MODE_ACTIVE, Heartbeat.MODE_STANDBY):
        raise MalformedMessage('mode', f'{message.mode} is not a MODE_* value')
    energy = float(message.energy)
    if not (math.isnan(energy) or 0.0 <= energy <= 1.0):
        raise MalformedMessage('energy', f'{energy} is outside [0, 1] (NaN = unknown)')
    position = check_position(building, message.partition, message.block)
    if message.assigned_partition > building.n_partitions:
        raise MalformedMessage('assigned_partition', f'{message.assigned_partition} is not in '
                               f'0..{building.n_partitions}')
    stamp_s = check_stamp(message.header.stamp, now_s, max_age_s)
    if previous is not None and message.sequence <= previous[0] and stamp_s <= previous[1]:
        raise MalformedMessage('sequence', f'{message.sequence} at {stamp_s:.2f} s repeats or '
                               f'precedes {previous[0]} at {previous[1]:.2f} s')
    return HeartbeatReport(health=health, energy=energy, position=position,
                           assigned_partition=int(message.assigned_partition),
                           standby=message.mode == Heartbeat.MODE_STANDBY,
                           sequence=int(message.sequence), stamp_s=stamp_s)


def order_to_msg(order: Order, stamp: Time) -> Assignment:
    """Return the Assignment message of an order."""
    return Assignment(
        header=Header(stamp=stamp), robot_name=order.robot, partition=order.partition,
        mode=Assignment.MODE_STANDBY if order.standby else Assignment.MODE_ACTIVE,
        reason=int(order.reason), detail=order.detail)


_ROBOT_STATE = {RobotMode.UNKNOWN: RobotState.STATE_UNKNOWN,
                RobotMode.WORKING: RobotState.STATE_WORKING,
                RobotMode.STANDBY: RobotState.STATE_STANDBY}


def team_to_msg(team: Team, stamp: Time, last_action: int) -> TeamState:
    """
    Return the TeamState message of the leader's picture of the team.

    :param last_action: the leader action last taken, 1-based as in the paper; 0 = none.
    """
    robots = [RobotState(robot_name=r.name, state=_ROBOT_STATE[r.mode], partition=r.partition,
                         block=r.block[1] if r.block else 0, energy=r.energy,
                         last_heard=seconds_to_time(r.last_heard_s), reason=r.reason)
              for r in team.robots.values()]
    return TeamState(header=Header(stamp=stamp), robots=robots,
                     partition_status=[int(s) for s in team.partition_status],
                     goal_achieved=team.goal_achieved, last_action=last_action)
