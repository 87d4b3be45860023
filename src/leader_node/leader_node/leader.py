"""Leader robot node: ROS glue around hrl_search_core.team and leader_policy."""

from __future__ import annotations

from functools import partial
from pathlib import Path
import sys

from hrl_search_core.building import Building, load_building
from hrl_search_core.leader import LeaderMDP
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.node_help import node_help, wants_help
from hrl_search_core.policy_cache import default_cache_dir, LEADER_POLICIES, leader_q
from hrl_search_core.team import Order, Team, TeamConfig
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, TeamState
from leader_node.conversions import (
    MalformedMessage, order_to_msg, parse_block_status, parse_heartbeat, team_to_msg)
from leader_node.qos import heartbeat_qos, LATCHED, REPORTS
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
import rclpy
from rclpy.context import Context
from rclpy.event_handler import QoSRequestedDeadlineMissedInfo, SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.publisher import Publisher

WARN_THROTTLE_S = 5.0


def _seconds(low: float, high: float, description: str, read_only: bool = True
             ) -> ParameterDescriptor:
    return ParameterDescriptor(
        description=description, read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])


NO_POLICY = 'none'
"""The ``policy`` value that switches decisions off (the rules still run)."""


class LeaderNode(Node):
    """
    Track the members' heartbeats and reports, order standby and reassignments.

    Every ``heartbeat_period`` the leader fails silent members (``a_i = 0``, standby) and
    gives a partition left without a working robot to one from a partition that has two.
    Every ``decision_period`` it takes the action its leader policy picks on its MDP state
    ``{A, B, C, G, Sb}`` (eq. 1-3). Orders go out on ``/<robot>/assignment``, latched.
    """

    def __init__(self, context: Context | None = None) -> None:
        """Declare parameters, solve or load the policy, wire topics and timers."""
        super().__init__('leader', context=context)
        building_file = self.declare_parameter(
            'building_file', '', ParameterDescriptor(
                description='Building YAML shared by sim, leader and members; '
                            'empty = the embedded paper building', read_only=True)).value
        timeout = self.declare_parameter(
            'heartbeat_timeout', 2.0, _seconds(
                0.1, 600.0, 'A member not heard for this long is failed and put on '
                'standby [s, sim time]')).value
        check_period = self.declare_parameter(
            'heartbeat_period', 0.5, _seconds(
                0.01, 60.0, "Members' heartbeat period; the leader checks for silent "
                'members this often [s, sim time]')).value
        state_period = self.declare_parameter(
            'team_state_period', 1.0, _seconds(
                0.05, 60.0, 'Period of /leader/team_state [s, sim time]')).value
        decision_period = self.declare_parameter(
            'decision_period', 1.0, _seconds(
                0.05, 600.0, "Period of the leader policy's decisions [s, sim time]")).value
        dwell = self.declare_parameter(
            'policy_dwell', 10.0, _seconds(
                0.0, 600.0, 'A robot keeps a policy order at least this long before the '
                'policy may change it [s, sim time]')).value
        policy_kind = self.declare_parameter(
            'policy', 'q_learning', ParameterDescriptor(
                description='Leader policy: q_learning (eq. 8 trained on the leader MDP, '
                            'from its solution), mdp (value iteration), or none (no '
                            'decisions: heartbeats, rules, orders and team state only, for '
                            'teams too large for the leader MDP, e.g. load tests)',
                read_only=True,
                additional_constraints=f'one of {", ".join(LEADER_POLICIES)}, '
                                       f'{NO_POLICY}')).value
        cache_dir = self.declare_parameter(
            'cache_dir', '', ParameterDescriptor(
                description='Folder of cached policies; empty = $XDG_CACHE_HOME/hrl_search',
                read_only=True)).value
        self._building: Building = load_building(building_file)
        self._team = Team(self._building, TeamConfig(heartbeat_timeout_s=timeout))
        self._policy: LeaderPolicy | None = None
        described = 'no policy'
        if policy_kind != NO_POLICY:
            mdp = LeaderMDP.for_building(self._building)
            q, computed = leader_q(
                mdp, policy_kind, cache_dir=Path(cache_dir) if cache_dir else default_cache_dir())
            self._policy = LeaderPolicy(mdp, q, dwell)
            described = (f'{policy_kind} policy over {mdp.n_states:,} states'
                         f'{" (computed now, cached)" if computed else " (from cache)"}')
        self._last_action = 0
        self.dropped_messages = 0

        self._assignment_pubs: dict[str, Publisher] = {
            name: self.create_publisher(Assignment, f'/{name}/assignment', LATCHED)
            for name in self._building.robot_names}
        self._team_pub = self.create_publisher(TeamState, '/leader/team_state', LATCHED)
        events = SubscriptionEventCallbacks(deadline=self._on_deadline_missed)
        for name in self._building.robot_names:
            self.create_subscription(Heartbeat, f'/{name}/heartbeat',
                                     partial(self._on_heartbeat, name),
                                     heartbeat_qos(timeout), event_callbacks=events)
            self.create_subscription(BlockStatus, f'/{name}/block_status',
                                     partial(self._on_block_status, name), REPORTS)
        self._check_timer = self.create_timer(check_period, self._on_check)
        self._state_timer = self.create_timer(state_period, self._publish_team_state)
        self._decision_timer = self.create_timer(decision_period, self._on_decide)
        self.get_logger().info(
            f'leading {len(self._building.robots)} robots in building '
            f'{self._building.name!r} ({self._building.n_partitions} partitions, '
            f'{len(self._building.survivors)} goals); heartbeat timeout {timeout} s; '
            f'{described}')

    @property
    def team(self) -> Team:
        """Return the leader's bookkeeping; tests that compose nodes in one process read it."""
        return self._team

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _drop(self, topic_robot: str, error: MalformedMessage) -> None:
        self.dropped_messages += 1
        self.get_logger().warning(
            f'dropped a malformed message from {topic_robot}: {error} '
            f'({self.dropped_messages} dropped so far)', throttle_duration_sec=WARN_THROTTLE_S)

    def _on_heartbeat(self, robot: str, message: Heartbeat) -> None:
        try:
            health, energy, position = parse_heartbeat(message, self._building, robot)
        except MalformedMessage as error:
            self._drop(robot, error)
            return
        order = self._team.heartbeat(robot, self._now_s(), health, energy, position)
        if order is not None:
            self._send([order] + self._team.cover_orphans())

    def _on_block_status(self, robot: str, message: BlockStatus) -> None:
        try:
            report = parse_block_status(message, self._building, robot)
        except MalformedMessage as error:
            self._drop(robot, error)
            return
        if self._team.block_report(*report):
            self._publish_team_state()

    def _on_check(self) -> None:
        orders = self._team.check_timeouts(self._now_s())
        self._send(orders + self._team.cover_orphans())

    def _on_decide(self) -> None:
        if self._policy is None:
            return  # policy:=none: the rules alone
        if all(robot.last_heard_s is None for robot in self._team.robots.values()):
            return  # nobody to lead yet
        action, orders = self._policy.decide(self._team, self._now_s())
        self._last_action = action + 1
        self._send(orders + self._team.cover_orphans())

    def _on_deadline_missed(self, info: QoSRequestedDeadlineMissedInfo) -> None:
        self.get_logger().debug(f'heartbeat deadline missed ({info.total_count} in all)')

    def _send(self, orders: list[Order]) -> None:
        stamp = self.get_clock().now().to_msg()
        for order in orders:
            if order.standby:
                self.get_logger().warning(f'{order.robot}: standby '
                                          f'({order.reason.name.lower()}: {order.detail})')
            else:
                self.get_logger().info(f'{order.robot}: partition {order.partition} '
                                       f'({order.reason.name.lower()}: {order.detail})')
            self._assignment_pubs[order.robot].publish(order_to_msg(order, stamp))
        if orders:
            self._publish_team_state()

    def _publish_team_state(self) -> None:
        self._team_pub.publish(
            team_to_msg(self._team, self.get_clock().now().to_msg(), self._last_action))


def main(args: list[str] | None = None) -> None:
    """Run the leader node until Ctrl-C or shutdown."""
    argv = sys.argv if args is None else args
    if wants_help(argv):
        print(node_help('leader_node', 'leader', LeaderNode.__doc__ or '', 'leader.yaml'))
        return
    rclpy.init(args=argv)
    node = LeaderNode()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
