"""Convert between hrl_search_msgs and the pure types of hrl_search_core.team."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from hrl_search_core.building import BlockId, Building
from hrl_search_core.team import Order, Team
from hrl_search_core.vocabulary import BlockStatus, Health, RobotMode
from hrl_search_msgs.msg import Assignment, BlockStatus as BlockStatusMsg, Heartbeat
from hrl_search_msgs.msg import RobotState, TeamState
from std_msgs.msg import Header


class MalformedMessage(ValueError):
    """A message whose fields are out of range; the node drops it and counts it."""


def _position(building: Building, partition: int, block: int) -> BlockId | None:
    if partition == 0 or block == 0:
        return None
    if (partition, block) not in building.cells:
        raise MalformedMessage(f'block {partition}.{block} is not in the building')
    return (partition, block)


def parse_heartbeat(message: Heartbeat, building: Building,
                    topic_robot: str) -> tuple[Health, float, BlockId | None]:
    """
    Check a heartbeat and return (health, energy, position).

    :param topic_robot: robot whose topic the message came on; must match robot_name.
    :raises MalformedMessage: if a field is out of range or names another robot.
    """
    if message.robot_name != topic_robot:
        raise MalformedMessage(f'robot_name {message.robot_name!r} on the topic of '
                               f'{topic_robot!r}')
    try:
        health = Health(message.health)
    except ValueError:
        raise MalformedMessage(f'health {message.health} is not a HEALTH_* value') from None
    energy = float(message.energy)
    if not (math.isnan(energy) or 0.0 <= energy <= 1.0):
        raise MalformedMessage(f'energy {energy} is outside [0, 1]')
    return health, energy, _position(building, message.partition, message.block)


def parse_block_status(message: BlockStatusMsg, building: Building,
                       topic_robot: str) -> tuple[BlockId, BlockStatus, float, bool]:
    """
    Check a block report and return (block, status, confidence, survivor_seen).

    :raises MalformedMessage: if a field is out of range or names another robot.
    """
    if message.robot_name != topic_robot:
        raise MalformedMessage(f'robot_name {message.robot_name!r} on the topic of '
                               f'{topic_robot!r}')
    block = _position(building, message.partition, message.block)
    if block is None:
        raise MalformedMessage('a block report must name a block')
    try:
        status = BlockStatus(message.status)
    except ValueError:
        raise MalformedMessage(f'status {message.status} is not a STATUS_* value') from None
    confidence = float(message.confidence)
    if not 0.0 <= confidence <= 1.0:
        raise MalformedMessage(f'confidence {confidence} is outside [0, 1]')
    return block, status, confidence, bool(message.survivor_seen)


def order_to_msg(order: Order, stamp: Time) -> Assignment:
    """Return the Assignment message of an order."""
    return Assignment(
        header=Header(stamp=stamp), robot_name=order.robot, partition=order.partition,
        mode=Assignment.MODE_STANDBY if order.standby else Assignment.MODE_ACTIVE,
        reason=int(order.reason), detail=order.detail)


def _seconds_to_time(seconds: float | None) -> Time:
    if seconds is None:
        return Time()
    whole = math.floor(seconds)
    return Time(sec=int(whole), nanosec=int(round((seconds - whole) * 1e9)) % 1_000_000_000)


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
                         last_heard=_seconds_to_time(r.last_heard_s), reason=r.reason)
              for r in team.robots.values()]
    return TeamState(header=Header(stamp=stamp), robots=robots,
                     partition_status=[int(s) for s in team.partition_status],
                     goal_achieved=team.goal_achieved, last_action=last_action)
