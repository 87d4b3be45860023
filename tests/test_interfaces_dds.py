"""Every hrl_search_msgs type crosses DDS between two processes with every field intact."""

import subprocess
import sys
import time

from harness import Processes, SCRIPTS, SUPPORT
from hrl_search_msgs.srv import InjectFault
from hrl_search_tools.echo import message_to_dict
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from samples import samples
import yaml

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
DEADLINE_S = 30.0

pytestmark = pytest.mark.system


def start_publisher(processes: Processes) -> subprocess.Popen[bytes]:
    """Start the sample publisher as its own process."""
    return processes.start('publisher', [sys.executable, str(SUPPORT / 'publish_samples.py')])


def test_every_message_type_arrives_intact(processes: Processes) -> None:
    publisher = start_publisher(processes)
    context = Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('receiver', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        received: dict[str, object] = {}
        expected = samples()
        for name, sample in expected.items():
            node.create_subscription(
                type(sample), f'/samples/{name}',
                lambda message, name=name: received.__setitem__(name, message), LATCHED)
        client = node.create_client(InjectFault, '/samples/inject_fault')
        deadline = time.monotonic() + DEADLINE_S
        while len(received) < len(expected) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        assert publisher.poll() is None, processes.log(publisher)
        assert sorted(received) == sorted(expected), f'missing: {set(expected) - set(received)}'
        for name, sample in expected.items():
            assert message_to_dict(received[name]) == message_to_dict(sample), name

        assert client.wait_for_service(timeout_sec=DEADLINE_S)
        future = client.call_async(
            InjectFault.Request(robot_name='member_3', fault=InjectFault.Request.FAULT_SENSOR))
        executor.spin_until_future_complete(future, timeout_sec=DEADLINE_S)
        response = future.result()
        assert response is not None and response.success
        assert response.message == f'member_3:{InjectFault.Request.FAULT_SENSOR}'
    finally:
        rclpy.try_shutdown(context=context)


def test_echo_prints_a_heartbeat_from_another_process(processes: Processes) -> None:
    start_publisher(processes)
    result = subprocess.run(
        [str(SCRIPTS / 'echo.sh'), '/samples/heartbeat', '--once', '--timeout', '30'],
        capture_output=True, text=True, timeout=90)
    assert result.returncode == 0, result.stderr
    document = result.stdout.split('\n---')[0]
    assert yaml.safe_load(document) == message_to_dict(samples()['heartbeat'])


def test_echo_times_out_on_a_silent_topic(ros_domain: int) -> None:
    result = subprocess.run(
        [str(SCRIPTS / 'echo.sh'), '/nobody/publishes/this', '--timeout', '2'],
        capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert 'no publisher of /nobody/publishes/this' in result.stderr
