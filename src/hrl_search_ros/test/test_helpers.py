"""Time conversion, --help detection, deliver-once and drop counting."""

from builtin_interfaces.msg import Time
from hrl_search_msgs.msg import BlockStatus
from hrl_search_ros.node_help import wants_help
from hrl_search_ros.stamps import seconds_to_time, time_to_seconds
from hrl_search_ros.subscriptions import _Once
from hrl_search_ros.validation import check_stamp, FUTURE_TOLERANCE_S, MalformedMessage
import pytest


def test_seconds_and_times_convert_both_ways():
    assert seconds_to_time(12.25) == Time(sec=12, nanosec=250_000_000)
    assert seconds_to_time(None) == Time() and seconds_to_time(-3.0) == Time()
    assert seconds_to_time(0.9999999999).nanosec <= 999_999_999
    assert time_to_seconds(Time(sec=3, nanosec=500_000_000)) == 3.5


def test_help_only_before_ros_args():
    assert wants_help(['leader', '--help'])
    assert not wants_help(['leader', '--ros-args', '-p', 'x:=--help'])


def test_each_message_is_delivered_once():
    seen = []
    once = _Once(seen.append)
    first = BlockStatus(robot_name='member_1', partition=1, block=2)
    once(first)
    once(BlockStatus(robot_name='member_1', partition=1, block=2))  # the other copy
    once(BlockStatus(robot_name='member_1', partition=1, block=3))
    assert seen == [first, BlockStatus(robot_name='member_1', partition=1, block=3)]


def test_stamps_too_old_or_too_far_ahead_are_refused():
    assert check_stamp(Time(sec=10), 10.5, 2.0) == 10.0
    with pytest.raises(MalformedMessage, match='future') as caught:
        check_stamp(Time(sec=int(11 + FUTURE_TOLERANCE_S)), 10.0, 2.0)
    assert caught.value.field == 'header.stamp'
    with pytest.raises(MalformedMessage, match='stale'):
        check_stamp(Time(sec=5), 10.0, 2.0)
