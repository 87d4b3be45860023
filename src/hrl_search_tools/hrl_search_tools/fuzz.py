"""
Malformed messages for the live fuzz: each is bad in at least one field.

Used by the fuzz system test and by ``scripts/bench.sh faults``.

A well-formed message from a stranger would be an intruder (issue 12 item 6), not bad input,
so every message made here must be refused by the receiving node's checks, for the building
the team runs in: a partition out of range is one past the building's last, a list of
partition statuses or goals has another length than the building's (:class:`Shape`; the
paper building's by default). Before 2026-12-15 they were the paper building's: partition 3
was "out of range", a valid block report and order on a building of three or more.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import math
import random
from typing import Any

from builtin_interfaces.msg import Time
from hrl_search_core.building import Building
from hrl_search_msgs.msg import (
    Assignment, BlockStatus, Heartbeat, MoveCommand, RobotState, TeamState)
from rclpy.node import Node
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Header

RATE_HZ = 150.0
"""Fuzz messages per second over all topics (camera frames are a small share of them)."""


@dataclass(frozen=True)
class Shape:
    """What of the building makes a message out of range: its robots, partitions and goals."""

    names: tuple[str, ...] = ('member_1', 'member_2', 'member_3')
    n_partitions: int = 2
    n_goals: int = 2

    @classmethod
    def of(cls, building: Building) -> Shape:
        """Return the shape of ``building``."""
        return cls(tuple(building.robot_names), building.n_partitions, building.n_goals)

    def beyond(self, rng: random.Random, high: int = 60_000) -> int:
        """Return a partition number past the building's last."""
        return rng.randrange(self.n_partitions + 1, high)

    @staticmethod
    def other_length(rng: random.Random, length: int) -> int:
        """Return a list length other than ``length``."""
        return rng.choice([k for k in (0, 1, length + 1) if k != length])


PAPER = Shape()


def _now(rng: random.Random) -> Header:
    return Header(stamp=Time(sec=rng.choice([0, 2_000_000_000, 1]),
                             nanosec=rng.randrange(1_000_000_000)))


def bad_heartbeat(rng: random.Random, robot: str, shape: Shape = PAPER) -> Heartbeat:
    """Return a heartbeat of ``robot`` that its receiver must drop."""
    good = Heartbeat(header=_now(rng), robot_name=robot, health=1, energy=0.5)
    return rng.choice([
        lambda: Heartbeat(),
        lambda: Heartbeat(header=good.header, robot_name=robot, health=rng.randrange(4, 256)),
        lambda: Heartbeat(header=good.header, robot_name=robot, health=1,
                          energy=rng.choice([-1.0, 2.0, -math.inf])),
        lambda: Heartbeat(header=good.header,
                          robot_name=rng.choice([*shape.names, 'x']) + '_', health=1),
        lambda: Heartbeat(header=good.header, robot_name=robot, health=1,
                          partition=shape.beyond(rng), block=1),
        lambda: Heartbeat(header=good.header, robot_name=robot, health=1,
                          assigned_partition=shape.beyond(rng)),
        lambda: Heartbeat(header=good.header, robot_name=robot, health=1, mode=7),
        lambda: good,  # stamped 0 (stale) or far ahead: refused on the stamp
    ])()


def bad_block_status(rng: random.Random, robot: str, shape: Shape = PAPER) -> BlockStatus:
    """Return a block report of ``robot`` that the leader and members must drop."""
    return rng.choice([
        lambda: BlockStatus(),
        lambda: BlockStatus(robot_name=robot, partition=shape.beyond(rng, 99), block=1,
                            status=1, confidence=0.9),
        lambda: BlockStatus(robot_name=robot, partition=1, block=1,
                            status=rng.randrange(3, 256), confidence=0.9),
        lambda: BlockStatus(robot_name=robot, partition=1, block=1, status=2,
                            confidence=rng.choice([math.nan, -1.0, 7.0])),
        lambda: BlockStatus(robot_name='intruder', partition=1, block=1, status=2,
                            confidence=1.0, survivor_seen=True),
        lambda: BlockStatus(robot_name=robot, partition=1, block=1, status=1, confidence=0.9,
                            claim_partition=shape.beyond(rng, 99), claim_block=1,
                            claim_underway=True),
        lambda: BlockStatus(robot_name=robot, partition=1, block=1, status=1, confidence=0.9,
                            claim_underway=True),
    ])()


def bad_battery(rng: random.Random) -> BatteryState:
    """Return a battery reading that the member must drop."""
    return BatteryState(percentage=rng.choice([math.nan, -0.5, 3.0, math.inf]),
                        present=rng.random() < 0.5)


def bad_assignment(rng: random.Random, robot: str, shape: Shape = PAPER) -> Assignment:
    """Return an order for ``robot`` that the member must drop."""
    return rng.choice([
        lambda: Assignment(robot_name=robot, partition=shape.beyond(rng)),
        lambda: Assignment(robot_name=robot, partition=1, mode=rng.randrange(2, 256)),
        lambda: Assignment(robot_name=robot, partition=1, reason=rng.randrange(8, 256)),
        lambda: Assignment(robot_name=rng.choice([*shape.names, '']) + '?', partition=1),
        lambda: Assignment(header=Header(stamp=Time(sec=2_000_000_000)), robot_name=robot,
                           partition=1, mode=Assignment.MODE_STANDBY),
    ])()


def bad_team_state(rng: random.Random, shape: Shape = PAPER) -> TeamState:
    """Return a team state that every member must drop."""
    robots = [RobotState(robot_name=rng.choice([*shape.names, 'ghost']), state=rng.randrange(4),
                         partition=rng.randrange(shape.n_partitions + 3))
              for _ in range(rng.randrange(5))]
    statuses, goals = [0] * shape.n_partitions, [False] * shape.n_goals
    return rng.choice([
        lambda: TeamState(),
        # issue 12's team state that stopped every member: a companion in no partition
        lambda: TeamState(robots=[RobotState(robot_name=shape.names[1 % len(shape.names)],
                                             state=1, partition=shape.n_partitions + 1)],
                          partition_status=statuses, goal_achieved=goals),
        lambda: TeamState(robots=robots,
                          partition_status=[rng.randrange(3, 9)] * shape.n_partitions,
                          goal_achieved=goals),
        lambda: TeamState(robots=robots, partition_status=[0] * shape.other_length(
            rng, shape.n_partitions), goal_achieved=[False] * shape.other_length(
            rng, shape.n_goals)),
    ])()


def bad_image(rng: random.Random) -> Image:
    """Return a camera frame that the member must drop."""
    width, height = rng.randrange(0, 9000), rng.randrange(0, 9000)
    return rng.choice([
        lambda: Image(),
        lambda: Image(encoding=rng.choice(['mono8', '16UC1', 'yuv422', '']), width=4,
                      height=4, step=12, data=bytes(48)),
        lambda: Image(encoding='rgb8', width=4, height=4, step=12,
                      data=bytes(rng.randrange(0, 47))),
        lambda: Image(encoding='rgb8', width=width, height=height, step=3 * width,
                      data=bytes(16)),
        lambda: Image(encoding='rgb8', width=4, height=4, step=2, data=bytes(8)),
    ])()


def bad_move(rng: random.Random, robot: str) -> MoveCommand:
    """Return a move command for ``robot`` that the sim must drop."""
    return rng.choice([
        lambda: MoveCommand(robot_name=robot, action=rng.choice([0, 6, 200])),
        lambda: MoveCommand(robot_name=robot + 'x', action=5),
        lambda: MoveCommand(header=Header(stamp=Time(sec=2_000_000_000)), robot_name=robot,
                            action=5),
    ])()


def fuzz_publishers(node: Node, robot: str, rng: random.Random, ns: str = '',
                    building: Building | None = None
                    ) -> list[tuple[Any, Callable[[], Any], float]]:
    """
    Return (publisher, make a bad message, weight) for each topic ``robot`` subscribes to.

    :param ns: the team's namespace ('' or e.g. '/team_a').
    :param building: the team's building (default: the paper building's shape).
    """
    shape = Shape.of(building) if building is not None else PAPER

    def pub(kind: type, topic: str) -> Any:
        return node.create_publisher(kind, f'{ns}/{robot}/{topic}', 10)

    return [
        (pub(Heartbeat, 'heartbeat'), lambda: bad_heartbeat(rng, robot, shape), 3.0),
        (pub(BlockStatus, 'block_status'), lambda: bad_block_status(rng, robot, shape), 2.0),
        (pub(BatteryState, 'battery'), lambda: bad_battery(rng), 2.0),
        (pub(Assignment, 'assignment'), lambda: bad_assignment(rng, robot, shape), 2.0),
        (pub(TeamState, 'team_state'), lambda: bad_team_state(rng, shape), 2.0),
        (pub(Image, 'camera/image_raw'), lambda: bad_image(rng), 0.2),
        (pub(MoveCommand, 'cmd_move'), lambda: bad_move(rng, robot), 2.0)]
