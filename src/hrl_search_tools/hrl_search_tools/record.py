"""
Record every topic of the ROS graph to an MCAP file, as ``ros2 bag record -a -s mcap`` does.

The wheels on PyPI carry no rosbag2. This tool subscribes to each topic it discovers (and
keeps discovering while it runs), takes each message as the serialized CDR bytes DDS
delivered, and writes them with the layout of rosbag2's MCAP storage, so ``ros2 bag info``,
``ros2 bag play`` and Foxglove open the file: profile ``ros2``, one schema per type named
``pkg/msg/Type`` with encoding ``ros2msg`` (the .msg text and, after a line of ``=`` and
``MSG: pkg/Type``, each type it uses), one channel per topic with message encoding ``cdr``
and the publishers' QoS as ``offered_qos_profiles``; log and publish times are the receive
time (wall clock, nanoseconds). Stops on SIGINT or SIGTERM (or after ``--duration``) and
writes the file's summary.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import functools
from pathlib import Path
import re
import signal
import sys
import time
from typing import Any, BinaryIO

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from hrl_search_tools.echo import matching_qos, message_class
from mcap.writer import CompressionType, Writer
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
import yaml

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16',
              'uint16', 'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
SEPARATOR = '=' * 80
DISCOVERY_PERIOD_S = 0.5


def _split_type(type_name: str) -> tuple[str, str]:
    """Return (package, Type) of ``pkg/msg/Type`` or ``pkg/Type``."""
    parts = type_name.split('/')
    if len(parts) not in (2, 3) or (len(parts) == 3 and parts[1] != 'msg'):
        raise ValueError(f'not a message type: {type_name!r}')
    return parts[0], parts[-1]


def _msg_text(package: str, name: str) -> str:
    try:
        share = Path(get_package_share_directory(package))
    except PackageNotFoundError:
        raise ValueError(f'no package {package!r} for {package}/{name}') from None
    path = share / 'msg' / f'{name}.msg'
    if not path.exists():
        raise ValueError(f'no definition {path}')
    return path.read_text()


def dependencies(text: str, package: str) -> list[str]:
    """
    Return the message types a .msg text uses, as ``pkg/Type``, in order of first use.

    :param text: the .msg file's text.
    :param package: the package the text is from (for types named without one).
    """
    found: list[str] = []
    for line in text.splitlines():
        tokens = line.split('#', 1)[0].split()
        if len(tokens) < 2:
            continue
        # 'pkg/Type[<=3] name' or 'string<=8 name': the type without array or bound.
        kind = re.split(r'[\[<]', tokens[0])[0]
        if kind in PRIMITIVES:
            continue
        full = kind if '/' in kind else f'{package}/{kind}'
        if full not in found:
            found.append(full)
    return found


def message_definition(type_name: str,
                       read: Callable[[str, str], str] = _msg_text) -> str:
    """
    Return the full ``ros2msg`` definition of a type, as rosbag2 writes it into a schema.

    :param type_name: ``pkg/msg/Type``.
    :param read: (package, Type) -> the .msg text; by default from the package's share/.
    :raises ValueError: if a definition is missing.
    """
    package, name = _split_type(type_name)
    root = read(package, name)
    seen = {f'{package}/{name}'}
    parts = [root]

    def append(text: str, context: str) -> None:
        for dependency in dependencies(text, context):
            if dependency in seen:
                continue
            seen.add(dependency)
            dep_package, dep_name = _split_type(dependency)
            dep_text = read(dep_package, dep_name)
            parts.append(f'\n{SEPARATOR}\nMSG: {dependency}\n{dep_text}')
            append(dep_text, dep_package)

    append(root, package)
    return ''.join(parts)


def _duration(nanoseconds: int) -> dict[str, int]:
    return {'sec': nanoseconds // 1_000_000_000, 'nsec': nanoseconds % 1_000_000_000}


def qos_yaml(profiles: list[QoSProfile]) -> str:
    """Return the publishers' QoS as rosbag2's ``offered_qos_profiles`` YAML."""
    return yaml.safe_dump([{
        'history': p.history.name.lower(),
        'depth': p.depth,
        'reliability': p.reliability.name.lower(),
        'durability': p.durability.name.lower(),
        'deadline': _duration(p.deadline.nanoseconds),
        'lifespan': _duration(p.lifespan.nanoseconds),
        'liveliness': p.liveliness.name.lower(),
        'liveliness_lease_duration': _duration(p.liveliness_lease_duration.nanoseconds),
        'avoid_ros_namespace_conventions': p.avoid_ros_namespace_conventions,
    } for p in profiles], sort_keys=False)


class McapFile:
    """An MCAP file in rosbag2's layout: schemas by type, channels by topic, CDR messages."""

    def __init__(self, stream: BinaryIO) -> None:
        self._writer = Writer(stream, compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library='hrl_search_tools record')
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[str, int] = {}

    def add_topic(self, topic: str, type_name: str, definition: str, offered_qos: str) -> None:
        """Register a topic (and its type's schema, once per type)."""
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding='ros2msg', data=definition.encode())
        self._channels[topic] = self._writer.register_channel(
            topic=topic, message_encoding='cdr', schema_id=self._schemas[type_name],
            metadata={'offered_qos_profiles': offered_qos, 'topic_type_hash': ''})
        self._sequence[topic] = 0

    def write(self, topic: str, data: bytes, time_ns: int) -> None:
        """Write one serialized message received at ``time_ns``."""
        self._writer.add_message(channel_id=self._channels[topic], log_time=time_ns,
                                 publish_time=time_ns, data=data,
                                 sequence=self._sequence[topic])
        self._sequence[topic] += 1

    def close(self) -> None:
        """Write the summary (statistics, indexes) and end the file."""
        self._writer.finish()


class Recorder(Node):
    """Subscribe to every topic the graph shows and write what arrives to an McapFile."""

    def __init__(self, output: McapFile, topics: list[str] | None) -> None:
        super().__init__('recorder', start_parameter_services=False)
        self._output = output
        self._only = set(topics) if topics else None
        self._recorded: dict[str, Any] = {}
        self.counts: dict[str, int] = {}
        self.discover()
        self.create_timer(DISCOVERY_PERIOD_S, self.discover)

    def discover(self) -> None:
        """Subscribe to each topic not recorded yet that has a publisher."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self._recorded or (self._only and topic not in self._only):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers or not types:
                continue
            type_name = types[0]
            try:
                message_type = message_class(type_name)
                definition = message_definition(type_name)
            except ValueError as exc:
                self.get_logger().warning(f'not recording {topic}: {exc}')
                self._recorded[topic] = None
                continue
            self._output.add_topic(topic, type_name, definition,
                                   qos_yaml([p.qos_profile for p in publishers]))
            self.counts[topic] = 0
            self._recorded[topic] = self.create_subscription(
                message_type, topic, functools.partial(self._on_message, topic),
                matching_qos(self, topic, depth=100), raw=True)
            self.get_logger().info(f'recording {topic} [{type_name}]')

    def _on_message(self, topic: str, data: bytes) -> None:
        self._output.write(topic, data, time.time_ns())
        self.counts[topic] += 1


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the command line (ROS arguments already removed)."""
    parser = argparse.ArgumentParser(
        prog='record.sh', description=(__doc__ or '').strip().split('\n\n')[0])
    parser.add_argument('output', type=Path, help='the MCAP file to write, e.g. mission.mcap')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC',
                        help='record only these topics (default: every topic)')
    parser.add_argument('--duration', type=float, default=None, metavar='S',
                        help='stop after S seconds (default: on SIGINT or SIGTERM)')
    return parser.parse_args(argv)


def main(args: list[str] | None = None) -> int:
    """Record until stopped; return 0 (2 if the file cannot be written)."""
    argv = sys.argv if args is None else args
    options = parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    try:
        stream = options.output.open('wb')
    except OSError as exc:
        print(f'record: cannot write {options.output}: {exc}', file=sys.stderr)
        return 2
    # SIGTERM (a launcher or the demo stopping us) ends the recording like Ctrl-C, so the
    # summary is written and the file is complete; rclpy's own handlers stay out of it.
    signal.signal(signal.SIGTERM, _interrupt)
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    output = McapFile(stream)
    node = Recorder(output, options.topics)
    start = time.monotonic()
    try:
        while rclpy.ok(context=node.context):
            rclpy.spin_once(node, timeout_sec=0.1)
            if options.duration is not None and time.monotonic() - start >= options.duration:
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        output.close()
        stream.close()
        total = sum(node.counts.values())
        node.get_logger().info(f'wrote {total} messages on {len(node.counts)} topics '
                               f'to {options.output}')
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
