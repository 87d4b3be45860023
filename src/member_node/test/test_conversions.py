"""The member's input checks: in range, or refused naming the field; never a crash later."""

import math

from builtin_interfaces.msg import Time
from hrl_search_core.building import load_building
from hrl_search_msgs.msg import Assignment, RobotState, TeamState
from hrl_search_ros.validation import FUTURE_TOLERANCE_S, MalformedMessage
from hypothesis import given, settings, strategies as st
from member_node.conversions import (
    image_to_rgb, parse_assignment, parse_battery, parse_team_state)
import numpy as np
import pytest
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Header

BUILDING = load_building()
NOW_S = 50.0
NAMES = st.sampled_from(['member_1', 'member_2', 'member_3', '', 'stranger'])
U8 = st.integers(0, 255)
U16 = st.integers(0, 65_535)


def header(seconds: float = NOW_S) -> Header:
    return Header(stamp=Time(sec=int(seconds)))


def robot_states():
    return st.builds(lambda name, state, partition: RobotState(
        robot_name=name, state=state, partition=partition), NAMES, st.integers(0, 4),
        st.integers(0, 4))


@settings(max_examples=400, deadline=None)
@given(robots=st.lists(robot_states(), max_size=5),
       statuses=st.lists(st.integers(0, 4), max_size=4),
       goals=st.lists(st.booleans(), max_size=4), sec=st.integers(0, 100))
def test_a_team_state_gives_companions_the_member_mdp_accepts_or_is_refused(
        robots, statuses, goals, sec):
    message = TeamState(header=header(sec), robots=robots, partition_status=statuses,
                        goal_achieved=goals)
    try:
        companions = parse_team_state(message, BUILDING, 'member_1', NOW_S)
    except MalformedMessage as error:
        assert error.field
        return
    # MemberMDP.encode takes a companion in 0..r: this is what crashed every member.
    assert all(1 <= p <= BUILDING.n_partitions for p in companions)
    assert len(statuses) == BUILDING.n_partitions and len(goals) == len(BUILDING.survivors)


def test_the_team_state_that_crashed_every_member_is_refused():
    message = TeamState(header=header(), robots=[
        RobotState(robot_name='member_2', state=RobotState.STATE_WORKING, partition=3)],
        partition_status=[0, 0], goal_achieved=[False, False])
    with pytest.raises(MalformedMessage) as caught:
        parse_team_state(message, BUILDING, 'member_1', NOW_S)
    assert caught.value.field == 'robots[0].partition'
    with pytest.raises(MalformedMessage, match='partition_status'):
        parse_team_state(TeamState(), BUILDING, 'member_1', NOW_S)  # an empty message


@settings(max_examples=300, deadline=None)
@given(name=NAMES, partition=U16, mode=U8, reason=U8, sec=st.integers(0, 100))
def test_an_assignment_is_accepted_in_range_or_refused(name, partition, mode, reason, sec):
    message = Assignment(header=header(sec), robot_name=name, partition=partition, mode=mode,
                         reason=reason)
    try:
        standby, parsed = parse_assignment(message, 'member_1', BUILDING, NOW_S)
    except MalformedMessage as error:
        assert error.field in ('robot_name', 'mode', 'reason', 'partition', 'header.stamp')
        return
    assert name == 'member_1' and reason <= 7 and sec <= NOW_S + FUTURE_TOLERANCE_S
    assert (0 if standby else 1) <= parsed <= BUILDING.n_partitions


@given(percentage=st.floats(allow_nan=True, allow_infinity=True, width=32),
       present=st.booleans(), sec=st.integers(0, 100))
def test_a_battery_reading_is_a_charge_or_refused(percentage, present, sec):
    message = BatteryState(header=header(sec), percentage=percentage, present=present)
    try:
        reading = parse_battery(message, NOW_S)
    except MalformedMessage as error:
        assert error.field in ('percentage', 'header.stamp')
        return
    assert 0.0 <= reading.percentage <= 1.0 and not math.isnan(reading.percentage)


@settings(max_examples=300, deadline=None)
@given(encoding=st.sampled_from(['rgb8', 'bgr8', 'rgba8', 'mono8', '', '16UC1']),
       width=st.integers(0, 40), height=st.integers(0, 40), pad=st.integers(-3, 3),
       extra=st.integers(-5, 5))
def test_an_image_is_decoded_to_its_size_or_refused(encoding, width, height, pad, extra):
    channels = 4 if encoding.endswith('a8') else 3
    step = max(0, width * channels + pad)
    message = Image(encoding=encoding, width=width, height=height, step=step,
                    data=bytes(max(0, height * step + extra)))
    try:
        rgb = image_to_rgb(message)
    except MalformedMessage as error:
        assert error.field in ('encoding', 'width, height', 'step', 'data')
        return
    assert rgb.shape == (height, width, 3) and rgb.dtype == np.uint8 and extra == 0


def test_channel_order_is_kept():
    message = Image(encoding='bgr8', width=1, height=1, step=3, data=bytes([1, 2, 3]))
    assert image_to_rgb(message).tolist() == [[[3, 2, 1]]]
