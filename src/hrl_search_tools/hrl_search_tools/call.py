"""
Call a ROS 2 service with a request written as YAML, like ``ros2 service call``, on rclpy.

The request's fields come from a YAML mapping (nested mappings fill nested messages); the
response is printed as YAML. Exits 0 when the service answered, 1 if there is no such
service within the timeout or it did not answer, 2 on a bad type or request.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from hrl_search_tools.echo import message_class, to_yaml
import rclpy
from rclpy.executors import ExternalShutdownException
import yaml


def fill_message(message: Any, values: dict[str, Any], path: str = '') -> Any:
    """
    Set the fields of a ROS message from a mapping, recursively.

    :param message: the message (or request) to fill, changed in place and returned.
    :param values: field name -> value; a mapping for a nested message.
    :param path: the field path so far, for error messages.
    :raises ValueError: on an unknown field or a value of the wrong type.
    """
    fields = message.get_fields_and_field_types()
    for name, value in values.items():
        where = f'{path}{name}'
        if name not in fields:
            raise ValueError(f'{type(message).__name__} has no field {where!r} '
                             f'(fields: {", ".join(fields)})')
        current = getattr(message, name)
        if isinstance(value, dict) and hasattr(current, 'get_fields_and_field_types'):
            fill_message(current, value, f'{where}.')
            continue
        try:
            setattr(message, name, value)
        except (AssertionError, TypeError, ValueError) as exc:
            raise ValueError(f'bad value for {where} ({fields[name]}): {value!r}: {exc}') \
                from None
    return message


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the command line (ROS arguments already removed)."""
    parser = argparse.ArgumentParser(
        prog='call.sh', description=(__doc__ or '').strip().split('\n\n')[0],
        epilog='example: call.sh /sim/inject_fault hrl_search_msgs/srv/InjectFault '
               "'{robot_name: member_2, fault: 1}'")
    parser.add_argument('service', help='service name, e.g. /sim/inject_fault')
    parser.add_argument('service_type', help='type, e.g. hrl_search_msgs/srv/InjectFault')
    parser.add_argument('request', nargs='?', default='{}',
                        help="the request's fields as a YAML mapping (default: {})")
    parser.add_argument('--timeout', type=float, default=10.0, metavar='S',
                        help='seconds to wait for the service and its answer (default 10)')
    return parser.parse_args(argv)


def main(args: list[str] | None = None) -> int:
    """Run the tool; return the exit code."""
    argv = sys.argv if args is None else args
    options = parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    # Generated messages check a field's type and range only with this set when their
    # module is imported (below, by message_class): a typo must not be sent as 0.
    os.environ.setdefault('ROS_PYTHON_CHECK_FIELDS', '1')
    try:
        service_type: Any = message_class(options.service_type)
        values = yaml.safe_load(options.request)
        if values is None:
            values = {}
        if not isinstance(values, dict):
            raise ValueError(f'the request must be a YAML mapping, not {options.request!r}')
        request = fill_message(service_type.Request(), values)
    except (ValueError, yaml.YAMLError) as exc:
        print(f'call: {exc}', file=sys.stderr)
        return 2
    rclpy.init(args=argv)
    node = rclpy.create_node('call_tool', start_parameter_services=False)
    try:
        client = node.create_client(service_type, options.service)
        if not client.wait_for_service(timeout_sec=options.timeout):
            print(f'call: no service {options.service} within {options.timeout} s',
                  file=sys.stderr)
            return 1
        print('requester: making request:\n' + to_yaml(request), flush=True)
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=options.timeout)
        response = future.result()
        if response is None:
            print(f'call: {options.service} did not answer within {options.timeout} s',
                  file=sys.stderr)
            return 1
        print('response:\n' + to_yaml(response), flush=True)
        return 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
