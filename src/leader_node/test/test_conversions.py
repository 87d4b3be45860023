"""The leader's input checks: every message is accepted in range or refused naming a field."""

import math

from builtin_interfaces.msg import Time
from hrl_search_core.building import load_building
from hrl_search_msgs.msg import BlockStatus, Heartbeat
from hrl_search_ros.block_reports import parse_block_status
from hrl_search_ros.validation import FUTURE_TOLERANCE_S, MalformedMessage
from hypothesis import given, settings, strategies as st
from leader_node.conversions import parse_heartbeat
import pytest
from std_msgs.msg import Header

BUILDING = load_building()
NOW_S = 100.0
TIMEOUT_S = 2.0
NAMES = st.sampled_from(['member_1', 'member_2', '', 'stranger', 'member_1 '])
U8 = st.integers(0, 255)
U16 = st.integers(0, 65_535)
FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=32)
STAMPS = st.floats(0.0, 2 * NOW_S)


def stamp(seconds: float) -> Header:
    return Header(stamp=Time(sec=int(seconds), nanosec=int((seconds % 1) * 1e9)))


def beat(**fields: object) -> Heartbeat:
    message = Heartbeat(header=stamp(NOW_S - 0.1), robot_name='member_1', sequence=7,
                        health=Heartbeat.HEALTH_OK, energy=0.9, partition=1, block=1,
                        assigned_partition=1)
    for name, value in fields.items():
        setattr(message, name, value)
    return message


@settings(max_examples=400, deadline=None)
@given(name=NAMES, health=U8, fault=U8, mode=U8, energy=FLOATS, partition=U16, block=U16,
       assigned=U16, at=STAMPS, sequence=st.integers(0, 20))
def test_a_heartbeat_is_accepted_in_range_or_refused(name, health, fault, mode, energy,
                                                     partition, block, assigned, at,
                                                     sequence):
    message = beat(robot_name=name, health=health, fault=fault, mode=mode, energy=energy,
                   partition=partition, block=block, assigned_partition=assigned,
                   header=stamp(at), sequence=sequence)
    try:
        report = parse_heartbeat(message, BUILDING, 'member_1', NOW_S, TIMEOUT_S,
                                 previous=(10, NOW_S - 1.0))
    except MalformedMessage as error:
        assert error.field and str(error).startswith(error.field)
        return
    assert name == 'member_1' and health <= 3 and fault <= 3 and mode <= 1
    assert math.isnan(report.energy) or 0.0 <= report.energy <= 1.0
    assert report.position is None or report.position in BUILDING.cells
    assert 0 <= report.assigned_partition <= BUILDING.n_partitions
    assert NOW_S - TIMEOUT_S <= report.stamp_s <= NOW_S + FUTURE_TOLERANCE_S
    assert sequence > 10 or report.stamp_s > NOW_S - 1.0


@pytest.mark.parametrize('fields, field', [
    ({'robot_name': 'member_2'}, 'robot_name'),
    ({'robot_name': ''}, 'robot_name'),
    ({'health': 9}, 'health'),
    ({'fault': 4}, 'fault'),
    ({'mode': 2}, 'mode'),
    ({'energy': -0.1}, 'energy'),
    ({'energy': math.inf}, 'energy'),
    ({'partition': 3, 'block': 1}, 'partition, block'),
    ({'partition': 1, 'block': 0}, 'partition, block'),
    ({'assigned_partition': 3}, 'assigned_partition'),
    ({'header': stamp(NOW_S + 6.0)}, 'header.stamp'),
    ({'header': stamp(NOW_S - 5.0)}, 'header.stamp'),
    ({'header': Header()}, 'header.stamp'),
])
def test_each_bad_heartbeat_field_is_named(fields, field):
    with pytest.raises(MalformedMessage) as caught:
        parse_heartbeat(beat(**fields), BUILDING, 'member_1', NOW_S, TIMEOUT_S)
    assert caught.value.field == field


def test_a_repeated_or_older_heartbeat_is_refused_and_a_restart_is_not():
    previous = (7, NOW_S - 0.1)
    with pytest.raises(MalformedMessage, match='sequence'):
        parse_heartbeat(beat(), BUILDING, 'member_1', NOW_S, TIMEOUT_S, previous)
    with pytest.raises(MalformedMessage, match='sequence'):
        parse_heartbeat(beat(sequence=3, header=stamp(NOW_S - 0.5)), BUILDING, 'member_1',
                        NOW_S, TIMEOUT_S, previous)
    restarted = parse_heartbeat(beat(sequence=0, header=stamp(NOW_S)), BUILDING, 'member_1',
                                NOW_S, TIMEOUT_S, previous)
    assert restarted.sequence == 0


@settings(max_examples=300, deadline=None)
@given(name=NAMES, partition=U16, block=U16, status=U8, confidence=FLOATS, at=STAMPS,
       survivor=st.booleans())
def test_a_block_report_is_accepted_in_range_or_refused(name, partition, block, status,
                                                        confidence, at, survivor):
    message = BlockStatus(header=stamp(at), robot_name=name, partition=partition, block=block,
                          status=status, confidence=confidence, survivor_seen=survivor)
    try:
        block_id, parsed, level, seen = parse_block_status(message, BUILDING, 'member_1',
                                                           NOW_S)
    except MalformedMessage as error:
        assert error.field
        return
    assert block_id in BUILDING.cells and 0 <= int(parsed) <= 2 and 0.0 <= level <= 1.0
    assert at <= NOW_S + FUTURE_TOLERANCE_S and seen is survivor
