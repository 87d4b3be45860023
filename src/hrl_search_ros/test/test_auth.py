"""The team's message authentication: signing, verifying, replays and key files."""

import math
import os
from pathlib import Path

from builtin_interfaces.msg import Time
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat
from hrl_search_ros.auth import (
    canonical_bytes, KeyFileError, make_key_file, MIN_KEY_BYTES, read_key_file, ReplayGuard,
    TeamAuth)
from hrl_search_ros.runner import StartupError, team_auth_from_parameter
from hrl_search_ros.validation import MalformedMessage
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Header

KEY = bytes(range(32))


def _beat(**fields: object) -> Heartbeat:
    values: dict[str, object] = {
        'header': Header(stamp=Time(sec=12, nanosec=5)), 'robot_name': 'member_1',
        'sequence': 7, 'health': 1, 'energy': 0.7, 'partition': 1, 'block': 2,
        'assigned_partition': 1}
    values.update(fields)
    return Heartbeat(**values)


def test_a_signed_message_verifies_after_the_wire():
    auth = TeamAuth(KEY)
    for message in (_beat(), _beat(energy=math.nan),
                    BlockStatus(robot_name='member_2', partition=2, block=3, status=2,
                                confidence=0.93, survivor_seen=True, sequence=4),
                    Assignment(robot_name='member_3', partition=2, reason=2, detail='policy',
                               sequence=9)):
        auth.sign(message)
        # float32 rounding and NaN survive serialization: the receiver computes the same mac
        received = deserialize_message(serialize_message(message), type(message))
        auth.verify(received)


@pytest.mark.parametrize('change', [
    {'energy': 0.71}, {'sequence': 8}, {'robot_name': 'member_2'},
    {'header': Header(stamp=Time(sec=13, nanosec=5))}, {'mode': 1}])
def test_any_changed_field_fails_the_mac(change):
    auth = TeamAuth(KEY)
    signed = auth.sign(_beat())
    altered = _beat(**change)
    altered.mac = signed.mac
    with pytest.raises(MalformedMessage, match='wrong') as caught:
        auth.verify(altered)
    assert caught.value.field == 'mac'


def test_unsigned_and_other_key_messages_are_refused():
    with pytest.raises(MalformedMessage, match='unsigned'):
        TeamAuth(KEY).verify(_beat())
    forged = TeamAuth(bytes(32 - i for i in range(32))).sign(_beat())
    with pytest.raises(MalformedMessage, match='wrong'):
        TeamAuth(KEY).verify(forged)


def test_the_type_name_is_signed():
    assert canonical_bytes(Assignment()).startswith(b'Assignment\0')
    assert canonical_bytes(Heartbeat()) != canonical_bytes(BlockStatus())


def test_replays_and_duplicates_are_dropped_a_restarted_sender_is_not():
    guard = ReplayGuard()
    guard.check('member_1', 5, 10.0)
    guard.accept('member_1', 5, 10.0)
    for sequence, stamp in ((5, 10.0), (4, 9.5), (5, 9.0), (900, 9.0)):  # 900: before a restart
        with pytest.raises(MalformedMessage) as caught:
            guard.check('member_1', sequence, stamp)
        assert caught.value.field == 'sequence'
    guard.check('member_1', 6, 10.5)
    guard.check('member_1', 0, 12.0)  # restarted: sequence 0 again, newer stamp
    guard.check('member_2', 0, 0.0)  # senders are separate


def test_key_files_open_to_others_are_refused_with_the_fix(tmp_path: Path):
    path = tmp_path / 'team.key'
    assert make_key_file(path) and not make_key_file(path)  # a second run keeps the key
    assert path.stat().st_mode & 0o777 == 0o600
    key = read_key_file(path)
    assert len(key) == 32 and key != bytes(32)
    for mode in (0o644, 0o640, 0o604, 0o660):
        os.chmod(path, mode)
        with pytest.raises(KeyFileError, match=f'mode {mode:04o}.*chmod 600') as caught:
            read_key_file(path)
        assert len(str(caught.value).splitlines()) == 1
    os.chmod(path, 0o600)
    short = tmp_path / 'short.key'
    short.write_bytes(b'x' * (MIN_KEY_BYTES - 1))
    os.chmod(short, 0o600)
    with pytest.raises(KeyFileError, match='at least'):
        read_key_file(short)
    with pytest.raises(KeyFileError, match='No such file'):
        read_key_file(tmp_path / 'missing.key')


def test_the_node_parameter_turns_authentication_on_or_off(tmp_path: Path):
    assert team_auth_from_parameter('') is None
    path = tmp_path / 'team.key'
    make_key_file(path)
    assert isinstance(team_auth_from_parameter(str(path)), TeamAuth)
    os.chmod(path, 0o644)
    with pytest.raises(StartupError, match='team_key_file.*chmod 600'):
        team_auth_from_parameter(str(path))
