"""Convert between ROS messages and the arrays and dataclasses of the member's core."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from hrl_search_core.building import BlockId
from hrl_search_core.vocabulary import Move
from hrl_search_msgs.msg import BlockStatus, MoveCommand, TeamState
from member_node.classifier import Classification
import numpy as np
from numpy.typing import NDArray
from sensor_msgs.msg import Image
from std_msgs.msg import Header

_CHANNEL_ORDER = {'rgb8': (0, 1, 2), 'bgr8': (2, 1, 0), 'rgba8': (0, 1, 2), 'bgra8': (2, 1, 0)}


def image_to_rgb(message: Image) -> NDArray[np.uint8]:
    """
    Return an (H, W, 3) uint8 RGB array of an 8-bit colour Image (rgb8, bgr8, rgba8, bgra8).

    :raises ValueError: for another encoding, or data too short for height x step.
    """
    order = _CHANNEL_ORDER.get(message.encoding)
    if order is None:
        raise ValueError(f'unsupported image encoding {message.encoding!r} '
                         f'(expected one of {", ".join(_CHANNEL_ORDER)})')
    channels = 4 if message.encoding.endswith('a8') else 3
    if message.width == 0 or message.height == 0 or message.step < message.width * channels:
        raise ValueError(f'bad image geometry {message.width}x{message.height}, '
                         f'step {message.step}')
    data = np.frombuffer(bytes(message.data), dtype=np.uint8)
    if data.size < message.height * message.step:
        raise ValueError(f'image data has {data.size} bytes, expected '
                         f'{message.height * message.step}')
    rows = data[:message.height * message.step].reshape(message.height, message.step)
    pixels = rows[:, :message.width * channels].reshape(message.height, message.width, channels)
    return np.ascontiguousarray(pixels[:, :, list(order)])


def block_status_msg(robot: str, block: BlockId, result: Classification,
                     stamp: Time) -> BlockStatus:
    """Return the BlockStatus report of one classified frame."""
    return BlockStatus(header=Header(stamp=stamp), robot_name=robot, partition=block[0],
                       block=block[1], status=result.status, confidence=result.confidence,
                       survivor_seen=result.survivor_seen)


def move_msg(robot: str, move: Move, sequence: int, stamp: Time) -> MoveCommand:
    """Return the MoveCommand of a move."""
    return MoveCommand(header=Header(stamp=stamp), robot_name=robot, action=int(move),
                       sequence=sequence)


def working_partitions(message: TeamState, exclude: str) -> tuple[int, ...]:
    """Return the partitions of the working robots of a team state, except ``exclude``."""
    return tuple(robot.partition for robot in message.robots
                 if robot.robot_name != exclude and robot.state == robot.STATE_WORKING)
