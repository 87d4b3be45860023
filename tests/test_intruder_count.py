"""
How the fault bench counts what the team acted on of an intruder's messages.

Only what the intruder caused counts: a real order taken once just after the intruder began
is not a replay (the CI failure of 2026-12-15: ``intruder_accepted`` 1 for member_2's real
order ``policy action 4: agent 2 -> partition 2``, which the member logged 12 ms after the
leader sent it, before the intruder's first message), a robot's own fault report explains a
fault order, a real report explains a partition's change; the same events without a real
cause count, each under its clause. A node in a domain of its own holds the intruder's
publishers; nothing is spun: the captures are fed as the subscriptions would.
"""

from __future__ import annotations

from collections.abc import Iterator
import os

from hrl_search_core.building import load_building
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, TeamState
from hrl_search_ros.auth import TeamAuth
from hrl_search_ros.stamps import seconds_to_time
from hrl_search_tools.intruder import DETAIL, Intruder
import pytest
import rclpy
from rclpy.context import Context
from std_msgs.msg import Header

AUTH = TeamAuth(os.urandom(32))
BEGAN = 1797311791.84
"""Wall time the intruder began [s]."""


@pytest.fixture
def intruder(ros_domain: int) -> Iterator[Intruder]:
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('intruder_count', context=context)
    try:
        yield Intruder(node, load_building(), '', AUTH)
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)


def _header(stamp_s: float) -> Header:
    return Header(stamp=seconds_to_time(stamp_s))


def _order(robot: str, sequence: int, detail: str, stamp_s: float = 30.0,
           reason: int = Assignment.REASON_POLICY) -> Assignment:
    return AUTH.sign(Assignment(header=_header(stamp_s), robot_name=robot, partition=2,
                                mode=Assignment.MODE_ACTIVE, reason=reason, sequence=sequence,
                                detail=detail))


def _taken(wall_s: float, order: Assignment) -> str:
    return (f'[INFO] [{wall_s:.9f}] [{order.robot_name}.member]: order: search partition 2 '
            f'({order.detail}), sequence {order.sequence}')


def _state(stamp_s: float, partition_2: int) -> TeamState:
    return TeamState(header=_header(stamp_s),
                     partition_status=[TeamState.PARTITION_UNKNOWN, partition_2])


def test_a_log_of_orders_reads_detail_and_sequence_old_lines_too() -> None:
    log = '\n'.join([
        '[INFO] [1797311786.65] [member_2.member]: order: search partition 1 (heard)',
        '[INFO] [1797311791.84] [member_2.member]: order: search partition 2 '
        '(policy action 4: agent 2 -> partition 2), sequence 5',
        '[WARN] [1797311791.85] [member_2.member]: dropped a malformed assignment: mac'])
    assert Intruder.taken(log) == [('heard', None),
                                   ('policy action 4: agent 2 -> partition 2', 5)]


def test_a_real_order_taken_once_after_the_intruder_began_is_no_replay(
        intruder: Intruder) -> None:
    real = _order('member_2', 5, 'policy action 4: agent 2 -> partition 2')
    intruder.recorder('member_2', 'assignment')(real)
    logs = {'member_2': _taken(BEGAN + 0.005, real)}
    assert intruder.accepted([], [], logs, BEGAN) == ({}, [])
    logs['member_2'] += '\n' + _taken(BEGAN + 0.3, real)  # the replay taken too
    by, why = intruder.accepted([], [], logs, BEGAN)
    assert by == {'replayed_orders': 1}, why


def test_a_forged_order_taken_counts_the_control_after_it_does_not(intruder: Intruder) -> None:
    forged = Assignment(robot_name='member_1', sequence=10**6 + 1, detail=DETAIL)
    logs = {'member_1': _taken(BEGAN - 1.0, forged)}  # before the intruder began: not its
    assert intruder.accepted([], [], logs, BEGAN) == ({}, [])
    logs['member_1'] += '\n' + _taken(BEGAN + 1.0, forged)
    assert intruder.accepted([], [], logs, BEGAN)[0] == {'forged_orders': 1}


def test_a_fault_order_counts_unless_the_robot_reported_a_fault(intruder: Intruder) -> None:
    order = _order('member_3', 9, 'reported a fault', 40.0, Assignment.REASON_FAULT)
    assert intruder.accepted([order], [], {}, BEGAN)[0] == {'fault_orders': 1}
    unsigned = Heartbeat(header=_header(39.5), robot_name='member_3',
                         health=Heartbeat.HEALTH_FAULT)
    intruder.recorder('member_3', 'heartbeat')(unsigned)  # the intruder's own: no cause
    assert intruder.accepted([order], [], {}, BEGAN)[0] == {'fault_orders': 1}
    intruder.recorder('member_3', 'heartbeat')(AUTH.sign(unsigned))
    assert intruder.accepted([order], [], {}, BEGAN) == ({}, [])


@pytest.mark.parametrize('lie, before, after, clause', [
    (BlockStatus.STATUS_HAZARDOUS, TeamState.PARTITION_UNKNOWN, TeamState.PARTITION_HAZARDOUS,
     'hazardous_lie'),
    (BlockStatus.STATUS_FRIENDLY, TeamState.PARTITION_HAZARDOUS, TeamState.PARTITION_FRIENDLY,
     'friendly_lie')])
def test_a_partition_change_counts_unless_a_real_report_said_so(
        intruder: Intruder, lie: int, before: int, after: int, clause: str) -> None:
    intruder.forged_reports[2] = lie
    states = [_state(50.0, before), _state(51.0, before), _state(52.0, after)]
    by, why = intruder.accepted([], states, {}, BEGAN)
    assert by == {clause: 1} and '51.00 and 52.00' in why[0], why
    assert intruder.accepted([], states[:2], {}, BEGAN) == ({}, [])  # no change: nothing
    report = BlockStatus(header=_header(51.5), robot_name='member_1', partition=2, block=1,
                         status=lie, confidence=1.0)
    intruder.recorder('member_1', 'block_status')(report)  # unsigned: the intruder's own
    assert intruder.accepted([], states, {}, BEGAN)[0] == {clause: 1}
    intruder.recorder('member_1', 'block_status')(AUTH.sign(report))
    assert intruder.accepted([], states, {}, BEGAN) == ({}, [])
