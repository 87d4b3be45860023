"""Leader robot node: ROS glue around hrl_search_core.team, leader_policy and greedy_leader."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from functools import partial
import math
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticStatus
from hrl_search_core.building import Building
from hrl_search_core.goal_belief import GoalBelief
from hrl_search_core.greedy_leader import GreedyLeader
from hrl_search_core.inbox import Inbox
from hrl_search_core.leader import LeaderModelTooLarge, LumpedLeaderMDP
from hrl_search_core.leader_extension import team_leader_mdp
from hrl_search_core.leader_policy import LeaderPolicy
from hrl_search_core.map_frame import BLOCK_SIZE_M
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.policy_cache import default_cache_dir, LEADER_POLICIES, leader_policy
from hrl_search_core.team import Order, order_source, Team, TeamConfig
from hrl_search_core.transit import TransitRisk
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, TeamState
from hrl_search_ros.after_pending import AfterPending
from hrl_search_ros.auth import ReplayGuard
from hrl_search_ros.block_reports import BlockReport, parse_block_status
from hrl_search_ros.diagnostics import (
    Diagnostics, drop_values, heartbeat_values, status)
from hrl_search_ros.live_parameters import below, LiveParameters
from hrl_search_ros.qos import EVENTS, HEARTBEATS, LATCHED
from hrl_search_ros.runner import (
    building_from_parameter, run_node, StartupError, team_auth_from_parameter,
    TEAM_KEY_DESCRIPTION)
from hrl_search_ros.stamps import seconds_to_time, time_to_seconds
from hrl_search_ros.subscriptions import subscribe_draining, subscribe_with_history
from hrl_search_ros.validation import DropCounter, MalformedMessage
from leader_node.conversions import (
    HeartbeatReport, order_to_msg, parse_heartbeat, team_to_msg)
from leader_node.markers import team_markers
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.context import Context
from rclpy.node import Node
from rclpy.publisher import Publisher
from visualization_msgs.msg import MarkerArray


def _seconds(low: float, high: float, description: str, read_only: bool = True
             ) -> ParameterDescriptor:
    return ParameterDescriptor(
        description=description, read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])


NO_POLICY = 'none'
"""The ``policy`` value that switches decisions off (the rules still run)."""
FRONTIER_POLICY = 'greedy'
"""The ``policy`` value of the frontier leader: no model, so a team of any size."""
POLICY_KINDS = (*LEADER_POLICIES, FRONTIER_POLICY, NO_POLICY)
"""Every value of the ``policy`` parameter."""


CHECKS_PER_HEARTBEAT = 4
"""Silence checks per heartbeat period. A silent robot is failed at most a quarter period
after its timeout, so one whose last beat left just after its fault (a destroyed robot beats
until it hears so) is still failed within the timeout plus one period (issue 12)."""


class LeaderNode(Node):
    """
    Track the members' heartbeats and reports, order standby and reassignments.

    Four times a ``heartbeat_period`` the leader fails silent members (``a_i = 0``, standby); a
    fault or low fuel in a heartbeat means standby, a robot heard again is working (the
    paper's rules). Every ``decision_period`` it takes the action its leader policy picks on
    its MDP state ``{A, B, C, G, Sb}`` (eq. 1-3 with the goal-cover term of
    ``hrl_search_core.leader_extension``), on the block reports stamped at least 0.25 s
    before the period's due time, whenever they came (``hrl_search_core.inbox``: so a
    seed's mission repeats): every other order is the policy's, and each
    order names its source (policy or which rule). Robot topics are relative to the
    leader's namespace: orders go out on ``<robot>/assignment`` (latched), the team state
    on ``~/team_state`` and, for each member, ``<robot>/team_state``; its picture as RViz
    markers on ``~/markers`` (frame ``map``) and its heartbeat ages and drops on
    ``/diagnostics``. A leader started (or restarted) late counts no silence until its
    clock is valid, adopts each robot's assignment from its first heartbeat, and takes no
    decision until every robot is heard or one heartbeat timeout has passed.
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
                'standby [s, sim time]', read_only=False)).value
        check_period = self.declare_parameter(
            'heartbeat_period', 0.5, _seconds(
                0.01, 60.0, "Members' heartbeat period; the leader checks for silent "
                f'members {CHECKS_PER_HEARTBEAT} times as often [s, sim time]',
                read_only=False)).value
        state_period = self.declare_parameter(
            'team_state_period', 1.0, _seconds(
                0.05, 60.0, 'Period of the team state [s, sim time]', read_only=False)).value
        decision_period = self.declare_parameter(
            'decision_period', 1.0, _seconds(
                0.05, 600.0, "Period of the leader policy's decisions [s, sim time]",
                read_only=False)).value
        dwell = self.declare_parameter(
            'policy_dwell', 10.0, _seconds(
                0.0, 600.0, 'A robot keeps a policy order at least this long before the '
                'policy may change it [s, sim time]')).value
        policy_kind = self.declare_parameter(
            'policy', 'q_learning', ParameterDescriptor(
                description='Leader policy: q_learning (eq. 8 trained on the leader MDP, '
                            'from its solution), mdp (value iteration), greedy (the '
                            'frontier leader: spreads the robots over the partitions with '
                            'unsearched blocks; no model, for teams too large for the '
                            'leader MDP), or none (no decisions: heartbeats, rules, orders '
                            'and team state only, e.g. load tests)',
                read_only=True,
                additional_constraints=f'one of {", ".join(POLICY_KINDS)}')).value
        cache_dir = self.declare_parameter(
            'cache_dir', '', ParameterDescriptor(
                description='Folder of cached policies; empty = $XDG_CACHE_HOME/hrl_search',
                read_only=True)).value
        key_file = self.declare_parameter('team_key_file', '', ParameterDescriptor(
            description=TEAM_KEY_DESCRIPTION, read_only=True)).value
        self._building: Building = building_from_parameter(building_file)
        self._auth = team_auth_from_parameter(key_file)
        self._report_guard = ReplayGuard()
        self._order_sequence = 0
        self._timeout_s = timeout
        self._team = Team(self._building, TeamConfig(heartbeat_timeout_s=timeout))
        self._policy: LeaderPolicy | GreedyLeader | None = None
        described = 'no policy'
        if policy_kind not in POLICY_KINDS:
            raise StartupError(f'policy must be one of {", ".join(POLICY_KINDS)}, '
                               f'got {policy_kind!r}')
        if policy_kind == FRONTIER_POLICY:
            self._policy = GreedyLeader(self._building, dwell)
            described = 'greedy policy (the frontier leader, no model)'
        elif policy_kind != NO_POLICY:
            try:
                mdp = team_leader_mdp(self._building)
            except LeaderModelTooLarge as error:  # checked before anything is allocated
                raise StartupError(str(error)) from None
            self._policy, computed = leader_policy(
                mdp, policy_kind, dwell,
                cache_dir=Path(cache_dir) if cache_dir else default_cache_dir(),
                belief=GoalBelief(self._building, SensorModel.load().survivor_miss_rate(
                    self._team.config.min_confidence)),
                transit=TransitRisk(self._building))
            alike = ' (robots alike)' if isinstance(mdp, LumpedLeaderMDP) else ''
            described = (f'{policy_kind} policy over {mdp.n_states:,} states{alike}'
                         f'{" (computed now, cached)" if computed else " (from cache)"}')
        self._last_action = 0
        self._clock_start_s: float | None = None
        """The leader's first valid clock reading: silence and decisions count from here."""
        self._last_beat: dict[str, tuple[int, float]] = {}
        self._sent: dict[str, tuple[Order, float]] = {}
        """Robot -> its last order and the sim time it was sent."""
        """Robot -> (sequence, stamp) of its last accepted heartbeat."""
        self.dropped = DropCounter(self.get_logger())
        self._block_size = self.declare_parameter(
            'block_size', BLOCK_SIZE_M, ParameterDescriptor(
                description="Side of one block in the markers' map frame, as the sim's "
                            'block_size [m]', read_only=True,
                floating_point_range=[FloatingPointRange(from_value=3.0, to_value=20.0)])).value

        names = self._building.robot_names
        self._assignment_pubs: dict[str, Publisher] = {
            name: self.create_publisher(Assignment, f'{name}/assignment', LATCHED)
            for name in names}
        self._team_pubs: list[Publisher] = [
            self.create_publisher(TeamState, '~/team_state', LATCHED)] + [
            self.create_publisher(TeamState, f'{name}/team_state', LATCHED) for name in names]
        self._markers_pub = self.create_publisher(MarkerArray, '~/markers', LATCHED)
        self._diagnostics = Diagnostics(self, self._diagnostic_status)
        for name in names:
            subscribe_draining(self, Heartbeat, f'{name}/heartbeat',
                               partial(self._on_heartbeat, name), HEARTBEATS)
            subscribe_with_history(self, BlockStatus, f'{name}/block_status',
                                   partial(self._on_block_status, name), EVENTS)
        # Silence is judged after the heartbeats waiting beside the due timer are taken: a
        # leader that was itself delayed must not fail a robot whose beats came in time.
        self._check_soon = AfterPending(self, self._on_check)
        self._check_timer = self.create_timer(check_period / CHECKS_PER_HEARTBEAT,
                                              self._check_soon)
        self._state_timer = self.create_timer(state_period, self._publish_team_state)
        self._decision_period_s = decision_period
        self._order_stamp_s = 0.0
        """The stamp of the last order sent [s, sim time]."""
        self._reports: Inbox[BlockReport] = Inbox()
        """Block reports, folded into B and G at the decision their stamp is due for."""
        self._decision_timer = self.create_timer(decision_period, self._on_decide)
        self._live = LiveParameters(self, {
            'heartbeat_timeout': self._set_timeout,
            'heartbeat_period': lambda period: self._retime(
                '_check_timer', self._check_soon, period / CHECKS_PER_HEARTBEAT),
            'team_state_period': partial(self._retime, '_state_timer',
                                         self._publish_team_state),
            'decision_period': self._set_decision_period,
        }, (below('heartbeat_period', 'heartbeat_timeout'),))
        self.get_logger().info(
            f'leading {len(self._building.robots)} robots in building '
            f'{self._building.name!r} ({self._building.n_partitions} partitions, '
            f'{self._building.n_goals} goals); heartbeat timeout {timeout} s; '
            f'{described}')

    def _set_timeout(self, timeout: float) -> None:
        self._timeout_s = timeout
        self._team.config = replace(self._team.config, heartbeat_timeout_s=timeout)

    def _set_decision_period(self, period: float) -> None:
        self._decision_period_s = period
        self._retime('_decision_timer', self._on_decide, period)

    def _retime(self, attribute: str, callback: Callable[[], None], period: float) -> None:
        """Replace the timer in ``attribute`` with one of the new period."""
        self.destroy_timer(getattr(self, attribute))
        setattr(self, attribute, self.create_timer(period, callback))

    @property
    def team(self) -> Team:
        """Return the leader's bookkeeping; tests that compose nodes in one process read it."""
        return self._team

    def _now_s(self) -> float | None:
        """Return the clock [s], or None while it is not valid (sim time before /clock)."""
        nanoseconds = self.get_clock().now().nanoseconds
        if nanoseconds <= 0:
            return None
        if self._clock_start_s is None:
            self._clock_start_s = nanoseconds * 1e-9
        return nanoseconds * 1e-9

    def _settled(self, now_s: float) -> bool:
        """Return True once every robot is heard or a heartbeat timeout has passed."""
        assert self._clock_start_s is not None
        return (now_s - self._clock_start_s >= self._timeout_s
                or all(r.last_heard_s is not None for r in self._team.robots.values()))

    def _on_heartbeat(self, robot: str, message: Heartbeat) -> None:
        now_s = self._now_s()
        if now_s is None:
            return  # no clock yet: a heartbeat could not be timed
        try:
            if self._auth is not None:
                self._auth.verify(message)
            beat = parse_heartbeat(message, self._building, robot, now_s, self._timeout_s,
                                   self._last_beat.get(robot))
        except MalformedMessage as error:
            self.dropped.drop('heartbeat', error, robot)
            return
        self._last_beat[robot] = (beat.sequence, beat.stamp_s)
        if self._team.adopt(robot, beat.assigned_partition, beat.standby):
            self.get_logger().info(f'{robot}: adopted partition {beat.assigned_partition}'
                                   f'{" (standby)" if beat.standby else ""} from its heartbeat')
            if self._policy is not None:
                self._policy.keep(self._team, robot, now_s)
        order = self._team.heartbeat(robot, now_s, beat.health, beat.energy, beat.position)
        if order is not None:
            self._send([order], beat.stamp_s)
        else:
            self._resend_if_missed(robot, beat, now_s)

    def _resend_if_missed(self, robot: str, beat: HeartbeatReport, now_s: float) -> None:
        # Members subscribe volatile (any publisher connects), so a member that (re)starts
        # after an order missed it: its heartbeat says so; send the order again, at most
        # once per heartbeat timeout.
        sent = self._sent.get(robot)
        if sent is None or now_s - sent[1] < self._timeout_s:
            return
        order = sent[0]
        if (beat.assigned_partition, beat.standby) != (order.partition, order.standby):
            self.get_logger().info(f'{robot} reports partition {beat.assigned_partition}'
                                   f'{" (standby)" if beat.standby else ""}: sending its '
                                   'last order again')
            self._send([order], beat.stamp_s)

    def _on_block_status(self, robot: str, message: BlockStatus) -> None:
        now_s = self._now_s()
        if now_s is None:
            return
        sent = (message.sequence, time_to_seconds(message.header.stamp))
        try:
            if self._auth is not None:  # signed reports: also refuse replays
                self._auth.verify(message)
                self._report_guard.check(robot, *sent)
            report = parse_block_status(message, self._building, robot, now_s)
        except MalformedMessage as error:
            self.dropped.drop('block_status', error, robot)
            return
        self._report_guard.accept(robot, *sent)
        self._reports.put(sent[1], (robot, sent[0]), report)

    def _on_check(self) -> None:
        now_s = self._now_s()
        if now_s is None:
            return
        self._send(self._team.check_timeouts(now_s), now_s)

    def _on_decide(self) -> None:
        now_s = self._now_s()
        if now_s is None:
            return
        # The period's due time, not the clock when the timer ran: the decision uses the
        # reports stamped up to the inbox's delay before it, however late this runs.
        due_s = math.floor(now_s / self._decision_period_s + 1e-9) * self._decision_period_s
        changed = [self._team.block_report(*report) for report in self._reports.take(due_s)]
        if any(changed):
            self._publish_team_state()
        if self._policy is None:
            return  # policy:=none: the rules alone
        if not self._settled(now_s) or all(
                robot.last_heard_s is None for robot in self._team.robots.values()):
            return  # nobody to lead yet, or the team is still being rebuilt
        action, orders = self._policy.decide(self._team, due_s)
        self._last_action = action + 1
        self._send(orders, due_s)

    def _send(self, orders: list[Order], cause_s: float) -> None:
        """
        Publish orders stamped with the sim time of their cause, not of their sending.

        The cause is the heartbeat that showed a rule's case, the decision's due time or
        the silence check: so an order's stamp, and the step of the member that uses it
        (``hrl_search_core.inbox``), do not depend on when this leader took its input.
        Stamps never go back (a member refuses an order older than the last one).
        """
        now_s = self.get_clock().now().nanoseconds * 1e-9
        self._order_stamp_s = max(cause_s, self._order_stamp_s)
        stamp = seconds_to_time(self._order_stamp_s)
        for order in orders:
            self._sent[order.robot] = (order, now_s)
            source = order_source(order.reason)
            if order.standby:
                self.get_logger().warning(f'{order.robot}: standby ({source}: {order.detail})')
            else:
                self.get_logger().info(f'{order.robot}: partition {order.partition} '
                                       f'({source}: {order.detail})')
            self._assignment_pubs[order.robot].publish(self._seal(order_to_msg(order, stamp)))
        if orders:
            self._publish_team_state()

    def _seal(self, message: Assignment) -> Assignment:
        """Give an order its sequence number and, if the team authenticates, its mac."""
        message.sequence = self._order_sequence
        self._order_sequence += 1
        return message if self._auth is None else self._auth.sign(message)

    def _publish_team_state(self) -> None:
        message = team_to_msg(self._team, self.get_clock().now().to_msg(), self._last_action)
        for publisher in self._team_pubs:
            publisher.publish(message)
        self._markers_pub.publish(team_markers(self._team, message.header.stamp,
                                               self._block_size))

    def _diagnostic_status(self) -> DiagnosticStatus:
        nanoseconds = self.get_clock().now().nanoseconds
        level, text, values = heartbeat_values(
            nanoseconds * 1e-9 if nanoseconds > 0 else None,
            {name: robot.last_heard_s for name, robot in self._team.robots.items()},
            self._timeout_s)
        return status(f'{self.get_fully_qualified_name()}: team', 'leader', level, text,
                      values + [('reports late', str(self._reports.late))]
                      + drop_values(self.dropped.counts))

    def destroy_node(self) -> None:
        """Log what was dropped, then destroy the node."""
        if self.dropped.total:
            self.get_logger().info(self.dropped.summary())
        if self._reports.late:
            self.get_logger().info(f'{self._reports.late} block reports came after the decision '
                                   'that should have used them (a run that may not repeat)')
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Run the leader node until Ctrl-C or shutdown; return the exit code."""
    return run_node(LeaderNode, 'leader_node', 'leader', LeaderNode.__doc__ or '', args)
