"""
Convert between ROS messages and the arrays and dataclasses of the member's core.

The ``parse_*`` functions and :func:`image_to_rgb` check one received message and raise
:class:`~hrl_search_ros.validation.MalformedMessage` naming the first bad field; the node
drops that message, counts it and carries on.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion
from hrl_search_core.building import BlockId, Building
from hrl_search_core.map_frame import block_at, block_centre, MAP_FRAME
from hrl_search_core.member_agent import Claim
from hrl_search_core.vocabulary import Move
from hrl_search_msgs.msg import Assignment, BlockStatus, MoveCommand, RobotState, TeamState
from hrl_search_ros.validation import check_stamp, MalformedMessage
from member_node.classifier import Classification
import numpy as np
from numpy.typing import NDArray
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Header

_CHANNEL_ORDER = {'rgb8': (0, 1, 2), 'bgr8': (2, 1, 0), 'rgba8': (0, 1, 2), 'bgra8': (2, 1, 0)}
MAX_IMAGE_SIDE = 4096
"""Frames larger than this on a side are refused (a camera of ours sends 160 x 120) [px]."""


def image_to_rgb(message: Image) -> NDArray[np.uint8]:
    """
    Return an (H, W, 3) uint8 RGB array of an 8-bit colour Image (rgb8, bgr8, rgba8, bgra8).

    :raises MalformedMessage: for another encoding, a size of 0 or above
        :data:`MAX_IMAGE_SIDE`, a step shorter than a row, or data not height x step long.
    """
    order = _CHANNEL_ORDER.get(message.encoding)
    if order is None:
        raise MalformedMessage('encoding', f'{message.encoding!r} is not one of '
                               f'{", ".join(_CHANNEL_ORDER)}')
    channels = 4 if message.encoding.endswith('a8') else 3
    if not (0 < message.width <= MAX_IMAGE_SIDE and 0 < message.height <= MAX_IMAGE_SIDE):
        raise MalformedMessage('width, height', f'{message.width}x{message.height} is not in '
                               f'1..{MAX_IMAGE_SIDE} on each side')
    if message.step < message.width * channels:
        raise MalformedMessage('step', f'{message.step} is shorter than a row of '
                               f'{message.width * channels} bytes')
    data = np.frombuffer(bytes(message.data), dtype=np.uint8)
    if data.size != message.height * message.step:
        raise MalformedMessage('data', f'{data.size} bytes, expected height x step = '
                               f'{message.height * message.step}')
    rows = data.reshape(message.height, message.step)
    pixels = rows[:, :message.width * channels].reshape(message.height, message.width, channels)
    return np.ascontiguousarray(pixels[:, :, list(order)])


@dataclass(frozen=True)
class BatteryReading:
    """A checked battery message."""

    percentage: float
    """Charge [0, 1]."""


def parse_battery(message: BatteryState, now_s: float) -> BatteryReading:
    """
    Check a battery message (the charge must be a number in [0, 1], the stamp not ahead).

    Only the charge is read: ``present`` defaults to false, so a driver that never sets it
    must not count as a destroyed robot (destruction comes on ``destroyed``).

    :param now_s: the member's clock [s].
    :raises MalformedMessage: naming the bad field.
    """
    percentage = float(message.percentage)
    if not (math.isfinite(percentage) and 0.0 <= percentage <= 1.0):
        raise MalformedMessage('percentage', f'{percentage} is not a charge in [0, 1]')
    check_stamp(message.header.stamp, now_s, math.inf)
    return BatteryReading(percentage=percentage)


def parse_assignment(message: Assignment, robot: str, building: Building,
                     now_s: float) -> tuple[bool, int]:
    """
    Check an order for ``robot``; return (standby, partition).

    An order may be old (a latched order reaches a member that restarts), not from ahead.

    :raises MalformedMessage: naming the bad field.
    """
    if message.robot_name != robot:
        raise MalformedMessage('robot_name', f'{message.robot_name!r} on the topic of '
                               f'{robot!r}')
    if message.mode not in (Assignment.MODE_ACTIVE, Assignment.MODE_STANDBY):
        raise MalformedMessage('mode', f'{message.mode} is not a MODE_* value')
    if message.reason > Assignment.REASON_REASSIGNED:
        raise MalformedMessage('reason', f'{message.reason} is not a REASON_* value')
    standby = message.mode == Assignment.MODE_STANDBY
    low = 0 if standby else 1
    if not low <= message.partition <= building.n_partitions:
        raise MalformedMessage('partition', f'{message.partition} is not in '
                               f'{low}..{building.n_partitions}')
    check_stamp(message.header.stamp, now_s, math.inf)
    return standby, int(message.partition)


def parse_team_state(message: TeamState, building: Building, exclude: str,
                     now_s: float) -> tuple[int, ...]:
    """
    Check a team state; return the partitions of its working robots other than ``exclude``.

    Every robot must be one of the building's, in a known state and a partition of the
    building; the partition statuses and goals must match the building's counts.

    :raises MalformedMessage: naming the bad field.
    """
    names = set(building.robot_names)
    for index, robot in enumerate(message.robots):
        where = f'robots[{index}]'
        if robot.robot_name not in names:
            raise MalformedMessage(f'{where}.robot_name',
                                   f'{robot.robot_name!r} is not a robot of {building.name!r}')
        if robot.state > RobotState.STATE_STANDBY:
            raise MalformedMessage(f'{where}.state', f'{robot.state} is not a STATE_* value')
        if robot.partition > building.n_partitions:
            raise MalformedMessage(f'{where}.partition', f'{robot.partition} is not in '
                                   f'0..{building.n_partitions}')
    if len(message.partition_status) != building.n_partitions or any(
            status > TeamState.PARTITION_HAZARDOUS for status in message.partition_status):
        raise MalformedMessage('partition_status', f'{list(message.partition_status)} is not '
                               f'{building.n_partitions} PARTITION_* values')
    if len(message.goal_achieved) != building.n_goals:
        raise MalformedMessage('goal_achieved', f'{len(message.goal_achieved)} goals, the '
                               f'building has {building.n_goals}')
    check_stamp(message.header.stamp, now_s, math.inf)
    return tuple(robot.partition for robot in message.robots
                 if robot.robot_name != exclude and robot.state == RobotState.STATE_WORKING
                 and robot.partition > 0)


def parse_pose(message: PoseStamped, building: Building, tolerance_m: float,
               now_s: float) -> BlockId | None:
    """
    Check a pose report of the robot; return the block at whose centre it stands.

    :param tolerance_m: how far from a block's centre still counts as at it [m].
    :param now_s: the member's clock [s]; a pose stamped ahead of it is refused.
    :return: the block, or None while the robot is between blocks (on its way).
    :raises MalformedMessage: for a frame other than ``map``, a position that is not a
        number, or a stamp from the future.
    """
    if message.header.frame_id != MAP_FRAME:
        raise MalformedMessage('header.frame_id', f'{message.header.frame_id!r} is not '
                               f'{MAP_FRAME!r}')
    x, y = float(message.pose.position.x), float(message.pose.position.y)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MalformedMessage('pose.position', f'({x}, {y}) is not a position')
    check_stamp(message.header.stamp, now_s, math.inf)
    return block_at(building, x, y, tolerance_m)


HEADING = Quaternion(z=math.sin(math.pi / 4), w=math.cos(math.pi / 4))
"""A goal's heading: facing +y (Straight), the way the sim's cameras look into a block."""


def goal_msg(building: Building, block: BlockId, stamp: Time) -> PoseStamped:
    """Return the navigation goal of a block: its centre in ``map``, facing Straight."""
    x, y = block_centre(building, block)
    return PoseStamped(header=Header(stamp=stamp, frame_id=MAP_FRAME),
                       pose=Pose(position=Point(x=x, y=y), orientation=HEADING))


def block_status_msg(robot: str, block: BlockId, result: Classification,
                     stamp: Time, claim: Claim | None = None) -> BlockStatus:
    """Return the BlockStatus report of one classified frame, with the robot's claim."""
    claimed = (0, 0) if claim is None else claim.block
    return BlockStatus(header=Header(stamp=stamp), robot_name=robot, partition=block[0],
                       block=block[1], status=result.status, confidence=result.confidence,
                       survivor_seen=result.survivor_seen, claim_partition=claimed[0],
                       claim_block=claimed[1],
                       claim_underway=claim is not None and claim.underway)


def move_msg(robot: str, move: Move, sequence: int, stamp: Time) -> MoveCommand:
    """Return the MoveCommand of a move."""
    return MoveCommand(header=Header(stamp=stamp), robot_name=robot, action=int(move),
                       sequence=sequence)
