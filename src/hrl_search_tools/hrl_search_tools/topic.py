"""
Inspect the topics of the ROS graph, like ``ros2 topic list | info | hz``, on plain rclpy.

The PyPI wheels carry no ``ros2`` command. ``list`` prints the topics (``-t``: with their
types), ``info`` a topic's type and its publishers and subscribers (``-v``: with their
nodes and QoS), ``hz`` the rate at which messages arrive, measured on the wall clock.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from typing import Any

from hrl_search_tools.echo import matching_qos, message_class
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.topic_endpoint_info import TopicEndpointInfo

POLL_S = 0.1
# What rmw reports for an endpoint whose node's discovery data has not arrived yet.
UNKNOWN_NODE = '_NODE_NAME_UNKNOWN_'


def wait_for_graph(node: Node, seconds: float, topic: str | None = None) -> None:
    """
    Spin ``node`` so discovery can fill its graph view.

    :param node: the tool's node.
    :param seconds: how long to wait at most.
    :param topic: stop as soon as this topic (a fully resolved name) has an endpoint and
        every endpoint's node is known.
    """
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and rclpy.ok(context=node.context):
        if topic is not None and _known(node, topic):
            return
        rclpy.spin_once(node, timeout_sec=POLL_S)


def _known(node: Node, topic: str) -> bool:
    endpoints = [*node.get_publishers_info_by_topic(topic),
                 *node.get_subscriptions_info_by_topic(topic)]
    return bool(endpoints) and all(e.node_name != UNKNOWN_NODE for e in endpoints)


def list_lines(node: Node, show_types: bool) -> list[str]:
    """Return one line per topic of the graph, sorted, as ``ros2 topic list [-t]`` prints."""
    return [f'{name} [{", ".join(types)}]' if show_types else name
            for name, types in sorted(node.get_topic_names_and_types())]


def _endpoint_lines(endpoint: TopicEndpointInfo) -> list[str]:
    qos = endpoint.qos_profile
    return [f'Node name: {endpoint.node_name}',
            f'Node namespace: {endpoint.node_namespace}',
            f'Topic type: {endpoint.topic_type}',
            f'Endpoint type: {endpoint.endpoint_type.name}',
            'QoS profile:',
            f'  Reliability: {qos.reliability.name}',
            f'  History (Depth): {qos.history.name} ({qos.depth})',
            f'  Durability: {qos.durability.name}',
            f'  Deadline: {qos.deadline.nanoseconds / 1e9:g} s',
            f'  Liveliness: {qos.liveliness.name}',
            '']


def info_lines(node: Node, topic: str, verbose: bool) -> list[str] | None:
    """Return what ``ros2 topic info [-v]`` prints for a topic, or None if it is unknown."""
    types = dict(node.get_topic_names_and_types()).get(topic)
    if not types:
        return None
    publishers = node.get_publishers_info_by_topic(topic)
    subscribers = node.get_subscriptions_info_by_topic(topic)
    lines = [f'Type: {", ".join(types)}', '', f'Publisher count: {len(publishers)}', '']
    if verbose:
        for endpoint in publishers:
            lines += _endpoint_lines(endpoint)
    lines += [f'Subscription count: {len(subscribers)}', '']
    if verbose:
        for endpoint in subscribers:
            lines += _endpoint_lines(endpoint)
    return lines[:-1]


class RateMeter:
    """Arrival times of the last ``window`` messages and the rate they make."""

    def __init__(self, window: int) -> None:
        self._window = window
        self.arrivals: list[float] = []
        self.count = 0

    def add(self, now: float) -> None:
        """Count one message that arrived at ``now`` (seconds)."""
        self.count += 1
        self.arrivals = (self.arrivals + [now])[-self._window - 1:]

    def report(self) -> str | None:
        """Return the rate as ``ros2 topic hz`` prints it, or None before two messages."""
        if len(self.arrivals) < 2:
            return None
        gaps = [b - a for a, b in zip(self.arrivals, self.arrivals[1:])]
        mean = statistics.fmean(gaps)
        return (f'average rate: {1.0 / mean:.3f}\n'
                f'\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s '
                f'std dev: {statistics.pstdev(gaps):.5f}s window: {len(gaps) + 1}')


def measure_rate(node: Node, topic: str, options: argparse.Namespace) -> int:
    """Print the topic's rate once a second; return the exit code."""
    wait_for_graph(node, options.timeout, topic)
    types = dict(node.get_topic_names_and_types()).get(topic)
    if not types:
        print(f'topic: no publisher of {topic} within {options.timeout} s', file=sys.stderr)
        return 1
    meter = RateMeter(options.window)

    def on_message(_: Any) -> None:
        meter.add(time.monotonic())

    # Raw: counting needs no deserialization, so a fast camera topic costs little.
    node.create_subscription(message_class(types[0]), topic, on_message,
                             matching_qos(node, topic), raw=True)
    start = last_report = time.monotonic()
    while rclpy.ok(context=node.context):
        rclpy.spin_once(node, timeout_sec=POLL_S)
        now = time.monotonic()
        if now - last_report >= 1.0:
            last_report = now
            print(meter.report() or 'no new messages', flush=True)
        if options.count is not None and meter.count >= options.count:
            print(meter.report() or 'no new messages', flush=True)
            return 0
        if options.duration is not None and now - start >= options.duration:
            return 0 if meter.count else 1
    return 0


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the command line (ROS arguments already removed)."""
    parser = argparse.ArgumentParser(
        prog='topic.sh', description=(__doc__ or '').strip().split('\n\n')[0])
    commands = parser.add_subparsers(dest='command', required=True)
    listing = commands.add_parser('list', help='print the topics of the graph')
    listing.add_argument('-t', '--show-types', action='store_true',
                         help='print each topic type after its name')
    info = commands.add_parser('info', help="print a topic's type, publishers, subscribers")
    info.add_argument('topic', help='topic name, e.g. /member_1/heartbeat')
    info.add_argument('-v', '--verbose', action='store_true',
                      help='print each endpoint with its node and QoS')
    hz = commands.add_parser('hz', help='print the rate of a topic once a second')
    hz.add_argument('topic', help='topic name, e.g. /member_1/camera/image_raw')
    hz.add_argument('--window', type=int, default=100, metavar='N',
                    help='measure over the last N messages (default 100)')
    hz.add_argument('--count', type=int, default=None, metavar='N',
                    help='print the rate after N messages and exit')
    hz.add_argument('--duration', type=float, default=None, metavar='S',
                    help='exit after S seconds (exit 1 if no message came)')
    for sub in (listing, info, hz):
        sub.add_argument('--timeout', type=float, default=2.0, metavar='S',
                         help='seconds to wait for discovery (default 2)')
    return parser.parse_args(argv)


def main(args: list[str] | None = None) -> int:
    """Run the tool; return 0 on success, 1 if the topic is not there."""
    argv = sys.argv if args is None else args
    options = parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    rclpy.init(args=argv)
    node = rclpy.create_node('topic_tool', start_parameter_services=False)
    try:
        if options.command == 'list':
            wait_for_graph(node, options.timeout)
            print('\n'.join(list_lines(node, options.show_types)))
            return 0
        topic = node.resolve_topic_name(options.topic)
        if options.command == 'info':
            wait_for_graph(node, options.timeout, topic)
            lines = info_lines(node, topic, options.verbose)
            if lines is None:
                print(f'Unknown topic {topic}', file=sys.stderr)
                return 1
            print('\n'.join(lines))
            return 0
        return measure_rate(node, topic, options)
    except ValueError as exc:
        print(f'topic: {exc}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
