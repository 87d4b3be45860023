"""
scripts/topic.sh and scripts/call.sh against real publishers and services in other processes.

The sample publisher (support/publish_samples.py) latches one message per hrl_search_msgs
type and serves /samples/inject_fault; support/publish_rate.py publishes at a known rate.
"""

from __future__ import annotations

import subprocess
import sys

from harness import Processes, SCRIPTS, SUPPORT
import pytest
import yaml

pytestmark = pytest.mark.system


def run(*args: str, timeout: float = 90) -> subprocess.CompletedProcess[str]:
    """Run a script of scripts/ and return what it printed."""
    return subprocess.run([str(SCRIPTS / args[0]), *args[1:]], capture_output=True, text=True,
                          timeout=timeout)


def test_list_and_info_see_another_process(processes: Processes) -> None:
    processes.start('publisher', [sys.executable, str(SUPPORT / 'publish_samples.py')])
    listed = run('topic.sh', 'list', '-t', '--timeout', '4')
    assert listed.returncode == 0, listed.stderr
    assert '/samples/heartbeat [hrl_search_msgs/msg/Heartbeat]' in listed.stdout.splitlines()

    info = run('topic.sh', 'info', '/samples/heartbeat', '-v', '--timeout', '20')
    assert info.returncode == 0, info.stderr
    lines = info.stdout.splitlines()
    assert lines[0] == 'Type: hrl_search_msgs/msg/Heartbeat'
    assert 'Publisher count: 1' in lines
    assert 'Node name: sample_publisher' in lines
    assert '  Durability: TRANSIENT_LOCAL' in lines

    unknown = run('topic.sh', 'info', '/nobody/here', '--timeout', '1')
    assert unknown.returncode == 1 and 'Unknown topic /nobody/here' in unknown.stderr


def test_hz_measures_a_known_rate(processes: Processes) -> None:
    processes.start('rate', [sys.executable, str(SUPPORT / 'publish_rate.py'), '/rate/chatter',
                             '20'])
    result = run('topic.sh', 'hz', '/rate/chatter', '--count', '40', '--timeout', '20')
    assert result.returncode == 0, result.stderr
    last = [line for line in result.stdout.splitlines() if line.startswith('average rate')][-1]
    rate = float(last.split(':')[1])
    # A loaded two-core machine delays some timer ticks; the mean stays near 20 Hz.
    assert 14.0 < rate < 23.0, result.stdout


def test_hz_exits_1_on_a_silent_topic(ros_domain: int) -> None:
    result = run('topic.sh', 'hz', '/nobody/here', '--timeout', '1')
    assert result.returncode == 1 and 'no publisher of /nobody/here' in result.stderr


def test_call_sends_a_yaml_request_and_prints_the_response(processes: Processes) -> None:
    processes.start('publisher', [sys.executable, str(SUPPORT / 'publish_samples.py')])
    result = run('call.sh', '/samples/inject_fault', 'hrl_search_msgs/srv/InjectFault',
                 '{robot_name: member_2, fault: 4}', '--timeout', '30')
    assert result.returncode == 0, result.stderr
    response = result.stdout.split('response:\n')[1].split('\n---')[0]
    assert yaml.safe_load(response) == {'success': True, 'message': 'member_2:4'}


def test_call_refuses_a_bad_request_and_a_missing_service(ros_domain: int) -> None:
    bad_field = run('call.sh', '/x', 'hrl_search_msgs/srv/InjectFault', '{robot: a}')
    assert bad_field.returncode == 2 and "no field 'robot'" in bad_field.stderr
    bad_value = run('call.sh', '/x', 'hrl_search_msgs/srv/InjectFault', '{fault: high}')
    assert bad_value.returncode == 2 and 'bad value for fault' in bad_value.stderr
    missing = run('call.sh', '/nobody/here', 'hrl_search_msgs/srv/InjectFault', '{fault: 1}',
                  '--timeout', '1')
    assert missing.returncode == 1 and 'no service /nobody/here' in missing.stderr


def test_help_of_each_command() -> None:
    for args in (['topic.sh', '--help'], ['call.sh', '--help'], ['record.sh', '--help']):
        result = run(*args)
        assert result.returncode == 0 and 'scripts/' in result.stdout, args
    for command in ('list', 'info', 'hz'):
        result = run('topic.sh', command, '--help')
        assert result.returncode == 0 and 'usage: topic.sh ' + command in result.stdout
