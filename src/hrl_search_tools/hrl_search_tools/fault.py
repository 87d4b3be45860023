"""
Call the sim's ``inject_fault`` service, for the faults the sim makes.

Destroy a robot, freeze it, drain its battery or break its camera, as
``scripts/inject_fault.sh`` does.

Prints the sim's answer; exits 0 if the fault was injected, 1 if the sim refused it, 2 if
no sim answered in time.
"""

from __future__ import annotations

import argparse
import sys

from hrl_search_msgs.srv import InjectFault
import rclpy

FAULTS = {'destroy': InjectFault.Request.FAULT_DESTROY,
          'freeze': InjectFault.Request.FAULT_FREEZE,
          'drain': InjectFault.Request.FAULT_DRAIN_BATTERY,
          'sensor': InjectFault.Request.FAULT_SENSOR}


def main(args: list[str] | None = None) -> int:
    """Inject one fault; return the exit code."""
    parser = argparse.ArgumentParser(description=(__doc__ or '').split('\n\n')[0])
    parser.add_argument('robot', help='robot name in the building file, e.g. member_2')
    parser.add_argument('fault', choices=sorted(FAULTS), help='fault to inject')
    parser.add_argument('--service', default='/sim/inject_fault',
                        help="the sim's service (default /sim/inject_fault; a team in a "
                             'namespace: /team_a/sim/inject_fault)')
    parser.add_argument('--timeout', type=float, default=10.0,
                        help='seconds to wait for the sim (default 10)')
    options = parser.parse_args(sys.argv[1:] if args is None else args)
    rclpy.init()
    node = rclpy.create_node('inject_fault')
    try:
        client = node.create_client(InjectFault, options.service)
        if not client.wait_for_service(timeout_sec=options.timeout):
            print(f'no sim answers on {options.service}', file=sys.stderr)
            return 2
        future = client.call_async(InjectFault.Request(robot_name=options.robot,
                                                       fault=FAULTS[options.fault]))
        rclpy.spin_until_future_complete(node, future, timeout_sec=options.timeout)
        response = future.result()
        if response is None:
            print(f'the sim did not answer within {options.timeout} s', file=sys.stderr)
            return 2
        print(response.message)
        return 0 if response.success else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
