"""The sim's input check of move commands."""

from builtin_interfaces.msg import Time
from hrl_search_core.vocabulary import Move
from hrl_search_msgs.msg import MoveCommand
from hrl_search_ros.validation import FUTURE_TOLERANCE_S, MalformedMessage
from hrl_search_sim.conversions import parse_move
from hypothesis import given, strategies as st
import pytest
from std_msgs.msg import Header


@given(name=st.sampled_from(['member_1', 'member_2', '']), action=st.integers(0, 255),
       sec=st.integers(0, 100))
def test_a_move_is_accepted_in_range_or_refused(name, action, sec):
    message = MoveCommand(header=Header(stamp=Time(sec=sec)), robot_name=name, action=action)
    try:
        move = parse_move(message, 'member_1', 50.0)
    except MalformedMessage as error:
        assert error.field in ('robot_name', 'action', 'header.stamp')
        return
    assert name == 'member_1' and move is Move(action) and sec <= 50 + FUTURE_TOLERANCE_S


def test_each_bad_move_field_is_named():
    with pytest.raises(MalformedMessage, match='^action'):
        parse_move(MoveCommand(robot_name='member_1', action=0), 'member_1', 1.0)
    with pytest.raises(MalformedMessage, match='^robot_name'):
        parse_move(MoveCommand(robot_name='member_2'), 'member_1', 1.0)
    with pytest.raises(MalformedMessage, match='^header.stamp'):
        parse_move(MoveCommand(header=Header(stamp=Time(sec=99)), robot_name='member_1'),
                   'member_1', 1.0)
