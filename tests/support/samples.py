"""
One sample of every hrl_search_msgs message, with a non-default value in every field.

Shared by the publishing process and the test that receives the samples over DDS, so a
field lost or mangled on the way shows up as a difference.
"""

from builtin_interfaces.msg import Time
from hrl_search_msgs.msg import (
    Assignment, BlockStatus, Heartbeat, MoveCommand, RobotState, TeamState)
from std_msgs.msg import Header


def header(sec: int) -> Header:
    """Return a header with a distinctive stamp and frame."""
    return Header(stamp=Time(sec=sec, nanosec=123_456_789), frame_id=f'frame_{sec}')


def robot_state(index: int) -> RobotState:
    """Return a team-state entry for robot ``index``."""
    return RobotState(robot_name=f'member_{index}', state=RobotState.STATE_STANDBY,
                      partition=index, block=index + 3, energy=0.25 * index,
                      last_heard=Time(sec=40 + index, nanosec=5), reason=f'reason {index}')


def samples() -> dict[str, object]:
    """Return ``{topic suffix: message}`` with one message of each type."""
    return {
        'heartbeat': Heartbeat(
            header=header(11), robot_name='member_2', sequence=4_000_000_001,
            health=Heartbeat.HEALTH_FAULT, energy=0.375, fault=Heartbeat.FAULT_SENSOR,
            partition=2, block=7, assigned_partition=1, mode=Heartbeat.MODE_STANDBY),
        'block_status': BlockStatus(
            header=header(12), robot_name='member_1', partition=1, block=6,
            status=BlockStatus.STATUS_HAZARDOUS, confidence=0.875, survivor_seen=True),
        'assignment': Assignment(
            header=header(13), robot_name='member_3', partition=2,
            mode=Assignment.MODE_STANDBY, reason=Assignment.REASON_HEARTBEAT_LOST,
            detail='no heartbeat for 2.5 s'),
        'team_state': TeamState(
            header=header(14), robots=[robot_state(1), robot_state(2)],
            partition_status=[TeamState.PARTITION_HAZARDOUS, TeamState.PARTITION_FRIENDLY],
            goal_achieved=[True, False, True], last_action=7),
        'move': MoveCommand(
            header=header(15), robot_name='member_1', action=MoveCommand.ACTION_BACK,
            sequence=99),
    }
