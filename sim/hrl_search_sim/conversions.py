"""Convert between the world's pure types and ROS messages."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, PoseStamped
from hrl_search_core.building import BlockId, Building
from hrl_search_core.map_frame import block_centre, MAP_FRAME
from hrl_search_core.vocabulary import Move
from hrl_search_msgs.msg import GroundTruth, MoveCommand
from hrl_search_ros.validation import check_stamp, MalformedMessage
from hrl_search_sim.world import GroundTruth as WorldTruth, RobotState
import numpy as np
from numpy.typing import NDArray
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Header


def parse_move(message: MoveCommand, robot: str, now_s: float) -> Move:
    """
    Check a move command on ``robot``'s topic and return the move.

    :param now_s: the sim's clock [s]; a command stamped ahead of it is refused.
    :raises MalformedMessage: naming the bad field.
    """
    if message.robot_name != robot:
        raise MalformedMessage('robot_name', f'{message.robot_name!r} on the topic of '
                               f'{robot!r}')
    if not Move.LEFT <= message.action <= Move.STAY:
        raise MalformedMessage('action', f'{message.action} is not an ACTION_* value')
    check_stamp(message.header.stamp, now_s, math.inf)
    return Move(message.action)


def image_to_msg(rgb: NDArray[np.uint8], stamp: Time, frame_id: str) -> Image:
    """Return an ``rgb8`` Image of an (H, W, 3) uint8 array."""
    height, width, _ = rgb.shape
    return Image(header=Header(stamp=stamp, frame_id=frame_id), height=height, width=width,
                 encoding='rgb8', is_bigendian=0, step=3 * width,
                 data=np.ascontiguousarray(rgb).tobytes())


def pose_msg(building: Building, block: BlockId, stamp: Time,
             block_size: float) -> PoseStamped:
    """Return a robot's pose: the centre of its block in ``map`` (orientation unused)."""
    x, y = block_centre(building, block, block_size)
    return PoseStamped(header=Header(stamp=stamp, frame_id=MAP_FRAME),
                       pose=Pose(position=Point(x=x, y=y)))


def battery_to_msg(state: RobotState, stamp: Time, frame_id: str) -> BatteryState:
    """
    Return the BatteryState of a robot.

    The battery is always ``present``; a destroyed robot's reads health DEAD. Destruction
    itself is the ``<robot>/destroyed`` topic (a ``BatteryState`` from a driver that never
    sets ``present`` must not silence a member).
    """
    health = (BatteryState.POWER_SUPPLY_HEALTH_DEAD if not state.alive
              else BatteryState.POWER_SUPPLY_HEALTH_GOOD)
    return BatteryState(
        header=Header(stamp=stamp, frame_id=frame_id), voltage=math.nan,
        temperature=math.nan, current=math.nan, charge=math.nan, capacity=math.nan,
        design_capacity=math.nan, percentage=float(state.energy),
        power_supply_status=BatteryState.POWER_SUPPLY_STATUS_DISCHARGING,
        power_supply_health=health,
        power_supply_technology=BatteryState.POWER_SUPPLY_TECHNOLOGY_LION,
        present=True)


def truth_to_msg(truth: WorldTruth, moves: dict[str, int], stamp: Time) -> GroundTruth:
    """Return the GroundTruth message of the world's truth."""
    blocks = sorted(truth.blocks)
    robots = list(truth.robots.values())
    return GroundTruth(
        header=Header(stamp=stamp, frame_id='world'), step=truth.step,
        block_partition=[b[0] for b in blocks], block_number=[b[1] for b in blocks],
        block_status=[GroundTruth.STATUS_HAZARDOUS if truth.blocks[b].burning
                      else GroundTruth.STATUS_FRIENDLY for b in blocks],
        survivor_present=[truth.blocks[b].survivor for b in blocks],
        robot_names=[r.name for r in robots],
        robot_partition=[r.position[0] for r in robots],
        robot_block=[r.position[1] for r in robots],
        robot_alive=[r.alive for r in robots],
        robot_energy=[float(r.energy) for r in robots],
        robot_moves=[moves[r.name] for r in robots])
