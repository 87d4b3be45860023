"""
The terms the whole system shares, defined once.

Block status, health, fault, robot mode, order reason, move. Every value is the
number of its ``hrl_search_msgs`` constant (named in each class's docstring), so a
node converts by ``int()`` and by the enum's constructor; ``tests/test_vocabulary_msgs.py``
checks each value against its ``.msg`` constant. This
module imports nothing of the project: every other module may import it.
"""

from __future__ import annotations

import enum


class BlockStatus(enum.IntEnum):
    """
    Status of a block or a partition, as in the paper (the member's Bc, the leader's B).

    BlockStatus.STATUS_*, GroundTruth.STATUS_*, TeamState.PARTITION_* (the leader's
    "hostile" partition is HAZARDOUS).
    """

    UNKNOWN = 0
    FRIENDLY = 1
    HAZARDOUS = 2


class Health(enum.IntEnum):
    """A member's self-reported health, Heartbeat.HEALTH_*."""

    UNKNOWN = 0
    OK = 1
    LOW_FUEL = 2
    FAULT = 3


class Fault(enum.IntEnum):
    """Kind of a member's fault when its health is FAULT, Heartbeat.FAULT_*."""

    NONE = 0
    SENSOR = 1
    ACTUATOR = 2
    OTHER = 3


class RobotMode(enum.IntEnum):
    """The leader's view of a robot, RobotState.STATE_*."""

    UNKNOWN = 0
    WORKING = 1
    STANDBY = 2


class Reason(enum.IntEnum):
    """Why an order was given, Assignment.REASON_*."""

    UNKNOWN = 0
    INITIAL = 1
    POLICY = 2
    HEARTBEAT_LOST = 3
    FAULT = 4
    LOW_FUEL = 5
    RECOVERED = 6
    REASSIGNED = 7


class Move(enum.IntEnum):
    """
    The member's five actions, eq. (5), numbered 1-5 as in the paper, MoveCommand.ACTION_*.

    Member case D of Table 9 ("action no. 2 moves to partition 2" from block 7)
    and case A ("move right ... to block 2" from block 1) fix Right = 2. The member
    MDP's action index is ``move - 1``.
    """

    LEFT = 1
    RIGHT = 2
    STRAIGHT = 3
    BACK = 4
    STAY = 5
