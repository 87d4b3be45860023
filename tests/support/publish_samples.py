"""
Publish every sample of ``samples.py`` on /samples/<name> and serve /samples/inject_fault.

Run as its own process by test_interfaces_dds.py. Topics are reliable and transient local,
so a subscriber that joins late still gets the sample; the service replies with the request
echoed in its message, so the caller can check both directions.
"""

import sys

from hrl_search_msgs.srv import InjectFault
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from samples import samples

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class SamplePublisher(Node):
    """Latch one sample per message type and answer fault-injection calls."""

    def __init__(self) -> None:
        super().__init__('sample_publisher')
        self._publishers = []
        for name, message in samples().items():
            publisher = self.create_publisher(type(message), f'/samples/{name}', LATCHED)
            publisher.publish(message)
            self._publishers.append(publisher)
        self._service = self.create_service(InjectFault, '/samples/inject_fault', self._on_fault)

    def _on_fault(self, request: InjectFault.Request,
                  response: InjectFault.Response) -> InjectFault.Response:
        response.success = True
        response.message = f'{request.robot_name}:{request.fault}'
        return response


def main() -> None:
    """Publish until killed."""
    rclpy.init(args=sys.argv)
    node = SamplePublisher()
    print('ready', flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
