"""
Print the messages on a topic as YAML, like ``ros2 topic echo``, on plain rclpy.

The wheels on PyPI carry no ``ros2`` command and no ``rosidl_runtime_py``, so this tool
finds the topic's type from the ROS graph, imports the message class, picks a QoS that
matches the publishers (best effort if any publisher is, transient local if all are) and
prints each message as a YAML document followed by ``---``.
"""

from __future__ import annotations

import argparse
import array
import importlib
import sys
import time
from typing import Any

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
import yaml

TOPIC_WAIT_POLL_S = 0.1


def message_class(type_name: str) -> type:
    """
    Import the class of a ROS interface type.

    :param type_name: ``'pkg/msg/Type'`` as the graph reports it (``'pkg/Type'`` also works).
    :return: the generated Python class.
    :raises ValueError: if the name is malformed or the package is not installed.
    """
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f'not a message type name: {type_name!r} (expected pkg/msg/Type)')
    package, kind, name = parts
    try:
        module = importlib.import_module(f'{package}.{kind}')
        return getattr(module, name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f'cannot import {type_name}: {exc} '
                         '(is its package built and sourced?)') from None


def message_to_dict(message: Any, no_arrays: bool = False) -> Any:
    """
    Convert a ROS message to plain Python data, fields in declaration order.

    :param message: a generated ROS message (or a value inside one).
    :param no_arrays: print ``'<sequence type: ..., length: N>'`` instead of long arrays,
        like ``ros2 topic echo --no-arr``.
    :return: dicts, lists and scalars ready for YAML.
    """
    if hasattr(message, 'get_fields_and_field_types'):
        return {field: _value_to_data(getattr(message, field), kind, no_arrays)
                for field, kind in message.get_fields_and_field_types().items()}
    return message


def _value_to_data(value: Any, kind: str, no_arrays: bool) -> Any:
    if isinstance(value, (array.array, np.ndarray, list, tuple, bytes)):
        if no_arrays:
            return f'<{kind}, length: {len(value)}>'
        items = value.tolist() if isinstance(value, (array.array, np.ndarray)) else list(value)
        return [message_to_dict(item, no_arrays) for item in items]
    if isinstance(value, (np.generic,)):
        return value.item()
    return message_to_dict(value, no_arrays)


def to_yaml(message: Any, no_arrays: bool = False) -> str:
    """Return one message as a YAML document, as ``ros2 topic echo`` prints it."""
    return yaml.safe_dump(message_to_dict(message, no_arrays), sort_keys=False,
                          default_flow_style=False, allow_unicode=True) + '---'


def matching_qos(node: Node, topic: str, depth: int = 10) -> QoSProfile:
    """
    Return a QoS that every current publisher of a topic can talk to.

    Best effort if any publisher is, transient local if all are; no deadline or lifespan,
    so any publisher matches.

    :param node: the node that subscribes (its graph view and namespace).
    :param topic: the topic, resolved against the node's namespace.
    :param depth: the history depth.
    """
    publishers = node.get_publishers_info_by_topic(node.resolve_topic_name(topic))
    best_effort = any(p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
                      for p in publishers)
    transient = bool(publishers) and all(
        p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return QoSProfile(
        depth=depth,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
        else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient
        else DurabilityPolicy.VOLATILE)


class TopicEcho(Node):
    """Subscribe to one topic of whatever type the graph says, and print what arrives."""

    def __init__(self, topic: str, once: bool, no_arrays: bool) -> None:
        super().__init__('echo', start_parameter_services=False)
        self._topic = topic
        self._once = once
        self._no_arrays = no_arrays
        self.received = 0
        self.done = False

    def resolve_type(self, timeout_s: float) -> str | None:
        """Wait up to ``timeout_s`` for a publisher of the topic; return its type name."""
        topic = self.resolve_topic_name(self._topic)
        deadline = time.monotonic() + timeout_s
        while rclpy.ok(context=self.context):
            # The QoS is chosen from the publishers (matching_qos): wait until the graph has
            # one, not only the topic's name (a latched message is missed by a volatile echo).
            for name, types in self.get_topic_names_and_types():
                if name == topic and types and self.get_publishers_info_by_topic(topic):
                    return str(types[0])
            if time.monotonic() >= deadline:
                return None
            time.sleep(TOPIC_WAIT_POLL_S)
        return None

    def subscribe(self, message_type: type) -> None:
        """Start printing messages of ``message_type``."""
        self.create_subscription(message_type, self._topic, self._on_message,
                                 matching_qos(self, self._topic))

    def _on_message(self, message: Any) -> None:
        print(to_yaml(message, self._no_arrays), flush=True)
        self.received += 1
        if self._once:
            self.done = True


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the command line (ROS arguments already removed)."""
    parser = argparse.ArgumentParser(
        prog='echo.sh', description='Print the messages on a ROS 2 topic as YAML documents.')
    parser.add_argument('topic', help='topic name, e.g. /member_1/heartbeat')
    parser.add_argument('message_type', nargs='?',
                        help='type, e.g. hrl_search_msgs/msg/Heartbeat (default: from the graph)')
    parser.add_argument('--once', action='store_true', help='exit after the first message')
    parser.add_argument('--timeout', type=float, default=None, metavar='S',
                        help='give up after S seconds (wall clock) without a message; exit 1')
    parser.add_argument('--no-arr', dest='no_arrays', action='store_true',
                        help='print array lengths instead of array contents')
    return parser.parse_args(argv)


def main(args: list[str] | None = None) -> int:
    """Run the tool; return 0 when a message was printed (or on Ctrl-C), 1 on timeout."""
    argv = sys.argv if args is None else args
    options = parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    rclpy.init(args=argv)
    node = TopicEcho(options.topic, options.once, options.no_arrays)
    start = time.monotonic()
    status = 0
    try:
        type_name = options.message_type or node.resolve_type(
            options.timeout if options.timeout is not None else float('inf'))
        if type_name is None:
            if rclpy.ok(context=node.context):
                print(f'echo: no publisher of {options.topic} within {options.timeout} s',
                      file=sys.stderr)
                return 1
            return 0
        node.subscribe(message_class(type_name))
        while not node.done and rclpy.ok(context=node.context):
            rclpy.spin_once(node, timeout_sec=0.1)
            if (options.timeout is not None and not node.received
                    and time.monotonic() - start > options.timeout):
                print(f'echo: no message on {options.topic} within {options.timeout} s',
                      file=sys.stderr)
                status = 1
                break
    except ValueError as exc:
        print(f'echo: {exc}', file=sys.stderr)
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    sys.exit(main())
