"""Convert between the world's pure types and ROS messages."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from hrl_search_msgs.msg import GroundTruth
from hrl_search_sim.world import GroundTruth as WorldTruth, RobotState
import numpy as np
from numpy.typing import NDArray
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Header


def seconds_to_time(seconds: float) -> Time:
    """Return a ROS time for a sim time in seconds."""
    whole = math.floor(seconds)
    return Time(sec=int(whole), nanosec=min(int(round((seconds - whole) * 1e9)), 999_999_999))


def image_to_msg(rgb: NDArray[np.uint8], stamp: Time, frame_id: str) -> Image:
    """Return an ``rgb8`` Image of an (H, W, 3) uint8 array."""
    height, width, _ = rgb.shape
    return Image(header=Header(stamp=stamp, frame_id=frame_id), height=height, width=width,
                 encoding='rgb8', is_bigendian=0, step=3 * width,
                 data=np.ascontiguousarray(rgb).tobytes())


def battery_to_msg(state: RobotState, stamp: Time, frame_id: str) -> BatteryState:
    """
    Return the BatteryState of a robot.

    A destroyed robot's battery reads ``present = False`` and health DEAD: that is how the
    robot's own computer learns it is gone (its member then falls silent).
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
        present=state.alive)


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
