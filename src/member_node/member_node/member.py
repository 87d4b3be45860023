"""
Member robot node: ROS glue around hrl_search_core.member_agent and the classifier.

Over 400 lines: one node's parameters (each with its description and range), topics and
callbacks read best together.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import TypeVar

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from hrl_search_core.inbox import Inbox
from hrl_search_core.learners import EpsilonSchedule, LearnerConfig, RULES
from hrl_search_core.member import MemberMDP, MemberModelTooLarge
from hrl_search_core.member_agent import (
    DEFAULT_KNOWLEDGE_TTL_S, DEFAULT_MOVE_TIMEOUT_S, DEFAULT_STAY_PERIOD_S, Frame, MemberAgent)
from hrl_search_core.member_health import HealthConfig, HealthMonitor
from hrl_search_core.policy_cache import default_cache_dir, member_values
from hrl_search_core.qtable_io import QTableError
from hrl_search_core.vocabulary import BlockStatus, Health, Move
from hrl_search_msgs.msg import (
    Assignment, BlockStatus as BlockStatusMsg, Heartbeat, MoveCommand, TeamState)
from hrl_search_ros.auth import ReplayGuard
from hrl_search_ros.block_reports import parse_block_status, parse_claim
from hrl_search_ros.diagnostics import (
    Diagnostics, drop_values, qtable_values, rate_value, RateMeter, status)
from hrl_search_ros.heartbeat_thread import HeartbeatThread
from hrl_search_ros.live_parameters import LiveParameters
from hrl_search_ros.qos import (
    CAMERA, COMMANDS, EVENTS, heartbeat_publisher, LATCHED, LATEST, POSES, REPORTS)
from hrl_search_ros.runner import (
    building_from_parameter, robot_of_building, run_node, StartupError, team_auth_from_parameter,
    TEAM_KEY_DESCRIPTION)
from hrl_search_ros.stamps import time_to_seconds
from hrl_search_ros.subscriptions import subscribe_with_history
from hrl_search_ros.validation import DropCounter, MalformedMessage
from member_node.conversions import (
    block_status_msg, goal_msg, image_to_rgb, move_msg, parse_assignment, parse_battery,
    parse_pose, parse_team_state)
from member_node.perception import (
    check_classification, ClassifierError, DEFAULT as DEFAULT_CLASSIFIER, load_classifier)
from member_node.qtable_store import JournaledQLearner, QTableStore
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.context import Context
from rclpy.node import Node
from rclpy.time import Time as RosTime
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Bool, Header

Signed = TypeVar('Signed', Heartbeat, BlockStatusMsg)

WARN_THROTTLE_S = 5.0
MODEL = 'member'


def _float(low: float, high: float, description: str, read_only: bool = True
           ) -> ParameterDescriptor:
    return ParameterDescriptor(
        description=description, read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])


class MemberNode(Node):
    """
    One member robot: classify frames, learn online, move, report to the leader.

    Started in the robot's namespace (``-r __ns:=/member_1``, or ``/fleet/member_1``); its
    name in the building file is the ``robot_name`` parameter, by default the namespace's
    last token. All its topics are relative to that namespace, the leader's team state
    included (``team_state``, which the leader publishes for each robot). The robot's block
    is the one its ``pose`` (``geometry_msgs/PoseStamped`` in ``map``, from the sim or a
    localisation) stands at the centre of, within ``arrival_tolerance``. One step per block
    (``hrl_search_core.member_agent``: the loop), whatever the camera's rate: a frame when a
    step is due is classified into the status of the robot's block (reported on
    ``block_status``), folded into the member MDP state, used for one eq. (8) (or eq. (7))
    update of the robot's own Q-table, and answered with the next move on ``cmd_move`` (our
    sim's input) and, for a move into another block, that block's centre on ``goal_pose``
    (``PoseStamped`` in ``map``, for a navigation stack). No further step is due until the
    pose reports another block (or ``move_timeout``); a Stay lasts ``stay_period``.
    A robot waits in its start block for the leader's first order; a robot on standby stays
    put and keeps its heartbeat; a robot told it is destroyed (``destroyed``, a
    ``std_msgs/Bool``, true) makes its table's last update (destruction, in
    ``hrl_search_core.member_agent``) and falls silent; its battery's ``present`` flag is
    not read. It
    hears its companions' block reports (``<robot>/block_status`` beside its namespace, at
    ``min_confidence`` or above): fire one robot saw, every robot avoids; and their claims
    (the block each drives into next, reported with its frame): a block a companion claimed
    first this robot leaves to it. Orders, team
    states, companions' reports and battery readings are used by their stamps
    (``hrl_search_core.inbox``): a step on a frame uses those stamped at least 0.25 s before
    it, whenever they came, so a seed's mission repeats (its health, told in heartbeats,
    takes each battery reading at once). The
    heartbeat has a node, clock and thread of its own (``<node>_heartbeat``), so the
    robot's work never delays it; the Q-table is saved as the rows the robot changed,
    written by a thread.
    """

    def __init__(self, context: Context | None = None) -> None:
        """Declare parameters, load the building and Q-table, wire topics and timers."""
        super().__init__('member', context=context)
        declare = self.declare_parameter
        building_file = declare('building_file', '', ParameterDescriptor(
            description='Building YAML shared by sim, leader and members; '
                        'empty = the embedded paper building', read_only=True)).value
        robot_name = declare('robot_name', '', ParameterDescriptor(
            description="The robot's name in the building file; empty = the last token of "
                        'the namespace', read_only=True)).value
        period = declare('heartbeat_period', 0.5, _float(
            0.01, 60.0, 'Heartbeat period [s, sim time]')).value
        rule = declare('learning_rule', 'eq8', ParameterDescriptor(
            description="Online update: 'eq8' (the paper's, bootstraps on the MDP's V(s')) "
                        "or 'eq7' (Q-learning, max_a Q(s', a))", read_only=True)).value
        if rule not in RULES:
            raise StartupError(f'parameter learning_rule={rule!r} is not one of '
                               f'{", ".join(RULES)}; set -p learning_rule:=eq8')
        config = LearnerConfig(
            alpha=declare('learning_rate', 0.1, _float(
                0.001, 1.0, 'Learning rate alpha of eq. (7)/(8)')).value,
            gamma=declare('discount', 0.9, _float(0.0, 0.999, 'Discount factor gamma')).value,
            rule=rule,
            epsilon=EpsilonSchedule(start=0.0, decay_steps=0, end=declare(
                'epsilon', 0.05, _float(0.0, 1.0, 'Exploration probability per move',
                                        read_only=False)).value))
        health = HealthConfig(
            low_fuel_threshold=declare('low_fuel_threshold', 0.1, _float(
                0.0, 1.0, 'Charge at or below which the robot reports low fuel [0, 1]',
                read_only=False)).value,
            camera_timeout_s=declare('camera_timeout', 15.0, _float(
                0.1, 600.0, 'No camera frame for this long is a fault [s, sim time]',
                read_only=False)).value)
        min_confidence = declare('min_confidence', 0.5, _float(
            0.0, 1.0, 'Frames classified below this confidence are not acted on [0, 1]',
            read_only=False)).value
        knowledge_ttl = declare('knowledge_ttl', DEFAULT_KNOWLEDGE_TTL_S, _float(
            0.1, 1e6, 'A friendly block seen longer ago than this counts as unknown again, '
            'so the robot revisits it [s, sim time]', read_only=False)).value
        stay_period = declare('stay_period', DEFAULT_STAY_PERIOD_S, _float(
            0.01, 600.0, 'How long a Stay step lasts: the next frame after it is a step '
            '(news such as an order ends it sooner) [s, sim time]', read_only=False)).value
        move_timeout = declare('move_timeout', DEFAULT_MOVE_TIMEOUT_S, _float(
            0.1, 3600.0, 'A move whose arrival the pose has not reported after this long is '
            'given up: the next frame is a step again [s, sim time]', read_only=False)).value
        self._arrival_tolerance = declare('arrival_tolerance', 1.0, _float(
            0.01, 100.0, "How far from a block's centre the pose may be for the robot to be "
                         'in that block [m]', read_only=False)).value
        classifier = declare('classifier', DEFAULT_CLASSIFIER, ParameterDescriptor(
            description='Camera classifier: a built-in name (hrl_search_opencv) or a '
                        'module:Name entry point of a class or object with classify(rgb)',
            read_only=True)).value
        try:
            self._classifier = load_classifier(classifier)
        except ClassifierError as error:
            raise StartupError(f'parameter classifier={classifier!r}: {error}; set '
                               f'-p classifier:={DEFAULT_CLASSIFIER}') from None
        cache_dir = declare('cache_dir', '', ParameterDescriptor(
            description='Folder of the cached member MDP solution; '
                        'empty = $XDG_CACHE_HOME/hrl_search', read_only=True)).value
        qtable_dir = declare('qtable_dir', '', ParameterDescriptor(
            description="Folder of the robot's Q-table file <robot>.npz; "
                        'empty = <cache_dir>/qtables/<building name>', read_only=True)).value
        self._save_period_s = declare('qtable_save_period', 30.0, _float(
            1.0, 86400.0, 'Save the Q-table this often [s, sim time]; also on shutdown',
            read_only=False)).value
        seed = declare('seed', 0, ParameterDescriptor(
            description='Seed of exploration', read_only=True,
            integer_range=[IntegerRange(from_value=0, to_value=2**31 - 1)])).value
        key_file = declare('team_key_file', '', ParameterDescriptor(
            description=TEAM_KEY_DESCRIPTION, read_only=True)).value

        self._auth = team_auth_from_parameter(key_file)
        self._order_guard = ReplayGuard()
        self._name = robot_name or self.get_namespace().rstrip('/').rsplit('/', 1)[-1]
        self._building = building_from_parameter(building_file)
        start = robot_of_building(
            self._building, self._name,
            'parameter robot_name' if robot_name else f'namespace {self.get_namespace()}').start
        self._mdp = MemberMDP(self._building)
        try:
            self._mdp.check_size()
        except MemberModelTooLarge as error:  # checked before anything is allocated
            raise StartupError(str(error)) from None
        cache = Path(cache_dir) if cache_dir else default_cache_dir()
        self._qtable_path = (Path(qtable_dir) if qtable_dir else
                             cache / 'qtables' / self._building.name) / f'{self._name}.npz'
        self._learner = self._make_learner(config, cache)
        self._health = HealthMonitor(health)
        self._agent = MemberAgent(
            self._mdp, start, self._learner, self._health,
            np.random.default_rng([seed, self._building.robot_names.index(self._name)]),
            min_confidence, knowledge_ttl, stay_period, move_timeout, name=self._name)
        self._order_partition = 0
        """The partition of the leader's last order (also of a standby order); 0 = none."""
        self._order_standby = True
        """True until the first order, and while the last order is standby (as heartbeats say)."""
        self._inputs: Inbox[Callable[[], None]] = Inbox()
        """News for the agent, used at the step its stamp is due for (class docstring)."""
        self._destroyed = False
        self._sequence = 0
        self._report_sequence = 0
        self._moves = 0
        self._held: Image | None = None
        """The latest frame that came while a move was underway (it may show the arrival)."""
        self.dropped = DropCounter(self.get_logger())
        self._frames = RateMeter()
        """Camera frames received, per second of the node's clock."""

        self._status_pub = self.create_publisher(BlockStatusMsg, 'block_status', REPORTS)
        self._move_pub = self.create_publisher(MoveCommand, 'cmd_move', COMMANDS)
        self._goal_pub = self.create_publisher(PoseStamped, 'goal_pose', LATCHED)
        # A frame of an arrival taken before its pose is held and stepped on when the pose
        # comes.
        self.create_subscription(PoseStamped, 'pose', self._on_pose, POSES)
        self.create_subscription(Image, 'camera/image_raw', self._on_image, CAMERA)
        # Volatile, so any publisher connects: battery and team state come every second, and
        # the leader re-sends an order a heartbeat shows was missed (a member restarted).
        for msg_type, topic, callback in (
                (BatteryState, 'battery', self._on_battery),
                (Assignment, 'assignment', self._on_assignment),
                (TeamState, 'team_state', self._on_team_state)):
            self.create_subscription(msg_type, topic, callback, LATEST)
        # Companions' block reports: what one robot sees, every robot knows (shared reports,
        # hrl_search_core.member_agent). Their topics sit beside this robot's namespace, where
        # the leader finds them too.
        team_ns = self.get_namespace().rstrip('/').rsplit('/', 1)[0]
        self._report_guard = ReplayGuard()
        for other in self._building.robot_names:
            if other != self._name:
                self.create_subscription(BlockStatusMsg, f'{team_ns}/{other}/block_status',
                                         partial(self._on_companion_report, other), EVENTS)
        # With history: a member that (re)starts after its robot was destroyed still learns it.
        subscribe_with_history(self, Bool, 'destroyed', self._on_destroyed, LATEST)
        self._save_timer = self.create_timer(self._save_period_s, self._save_in_background)
        self._diagnostics = Diagnostics(self, self._diagnostic_status)
        self._live = LiveParameters(self, {
            'epsilon': self._set_epsilon,
            'min_confidence': lambda value: setattr(self._agent, 'min_confidence', value),
            'knowledge_ttl': lambda value: setattr(self._agent, 'knowledge_ttl_s', value),
            'stay_period': lambda value: setattr(self._agent, 'stay_period_s', value),
            'move_timeout': lambda value: setattr(self._agent, 'move_timeout_s', value),
            'arrival_tolerance': partial(setattr, self, '_arrival_tolerance'),
            'camera_timeout': lambda value: self._set_health(replace(
                self._health.config, camera_timeout_s=value)),
            'low_fuel_threshold': lambda value: self._set_health(replace(
                self._health.config, low_fuel_threshold=value)),
            'qtable_save_period': self._set_save_period})
        # Last: it starts beating at once (issue 12: a late beat is a false alarm).
        self._heartbeat = HeartbeatThread(self, Heartbeat, 'heartbeat', period,
                                          heartbeat_publisher(period), self._beat)
        self.get_logger().info(
            f'{self._name} ready in block {start[0]}.{start[1]}: {self._mdp.n_states:,} member '
            f'states, {rule} updates, Q-table {self._qtable_path}')

    def _set_epsilon(self, epsilon: float) -> None:
        config = self._learner.config
        self._learner.config = replace(config, epsilon=replace(config.epsilon, end=epsilon))

    def _set_health(self, config: HealthConfig) -> None:
        self._health.config = config

    def _set_save_period(self, period: float) -> None:
        self.destroy_timer(self._save_timer)
        self._save_timer = self.create_timer(period, self._save_in_background)

    def _make_learner(self, config: LearnerConfig, cache: Path) -> JournaledQLearner:
        """Start from the member MDP solution, with the robot's saved rows if it has them."""
        values, solved = member_values(self._mdp, config.gamma, cache_dir=cache)
        if solved:
            self.get_logger().info(f'solved the member MDP, cached in {cache}')
        self._store = QTableStore(
            self._qtable_path, MODEL, values, config.gamma,
            {'n_states': self._mdp.n_states, 'n_actions': self._mdp.n_actions},
            {'rule': config.rule, 'robot': self._name})
        q = np.ascontiguousarray(self._mdp.q_backup(values, config.gamma))
        changed = None
        try:
            changed = self._store.load_into(q)
            self.get_logger().info(f'reloaded Q-table {self._qtable_path} '
                                   f'({changed.size} rows learned)')
        except QTableError as error:
            if self._qtable_path.exists():  # q is still the base: load_into checks first
                self.get_logger().warning(f'not using the Q-table on disk: {error}')
        return JournaledQLearner(self._mdp.n_states, self._mdp.n_actions, config, q_init=q,
                                 values=values, changed=changed)

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _drop(self, what: str, error: Exception) -> None:
        field = error.field if isinstance(error, MalformedMessage) else 'value'
        self.dropped.drop(what, MalformedMessage(field, str(error)))

    def _catch_up(self, frame: Image) -> float:
        """Give the agent the news due for a step on ``frame``; return the frame's stamp [s]."""
        stamp_s = time_to_seconds(frame.header.stamp)
        for news in self._inputs.take(stamp_s):
            news()
        return stamp_s

    def _on_image(self, message: Image) -> None:
        if self._destroyed:
            return
        self._frames.tick(self._now_s())
        # The frame's stamp, not the clock when it came: the step is the same on any machine.
        stamp_s = self._catch_up(message)
        self._health.camera_alive(stamp_s)
        if not self._agent.due(stamp_s):
            # Not classified: one step per block, however fast the camera (the class docstring).
            self._held = message if self._agent.target is not None else None
            return
        self._step(message, stamp_s)

    def _step(self, message: Image, now_s: float) -> None:
        self._held = None
        stamp = message.header.stamp
        try:
            result = check_classification(self._classifier.classify(image_to_rgb(message)))
        except ValueError as error:
            self._drop('a camera frame', error)
            return
        detour = self._agent.detour
        outcome = self._agent.step(Frame(result.status, result.survivor_seen, result.confidence,
                                         result.quality), now_s)
        if self._agent.detour not in (None, detour):
            goal = self._agent.detour
            self.get_logger().info(f'going round known fire to block {goal[0]}.{goal[1]}, '
                                   f'unsearched, of partition {goal[0]}')
        if outcome.report:
            report = block_status_msg(self._name, outcome.block, result, stamp, outcome.claim)
            report.sequence = self._report_sequence
            self._report_sequence += 1
            self._status_pub.publish(self._signed(report))
        self._send_move(outcome.move, stamp)

    def _send_move(self, move: Move, stamp: Time) -> None:
        # Every step is sent, Stay included (our sim charges a Stay's energy); a move into
        # another block also as its centre, the goal of a navigation stack.
        self._move_pub.publish(move_msg(self._name, move, self._moves, stamp))
        self._moves += 1
        if self._agent.target is not None:
            self._goal_pub.publish(goal_msg(self._building, self._agent.target, stamp))

    def _on_pose(self, message: PoseStamped) -> None:
        if self._destroyed:
            return
        try:
            block = parse_pose(message, self._building, self._arrival_tolerance, self._now_s())
        except MalformedMessage as error:
            self.dropped.drop('pose', error)
            return
        held = self._held
        if block is None or not self._agent.located(block) or held is None or time_to_seconds(
                held.header.stamp) < time_to_seconds(message.header.stamp):
            return
        stamp_s = self._catch_up(held)
        if self._agent.due(stamp_s):
            self._step(held, stamp_s)  # the frame of the arrival came before its pose

    def _on_battery(self, message: BatteryState) -> None:
        try:
            reading = parse_battery(message, self._now_s())
        except MalformedMessage as error:
            self.dropped.drop('battery', error)
            return
        self._health.battery(reading.percentage)  # low fuel is told at once, in heartbeats
        self._inputs.put(time_to_seconds(message.header.stamp), (3, '', 0),
                         partial(self._agent.battery, reading.percentage))

    def _on_destroyed(self, message: Bool) -> None:
        if message.data and not self._destroyed:
            self._destroyed = True
            td = self._agent.destroyed()  # the table learns it (saved with the rest)
            learnt = ('nothing to learn: it had not acted in this block' if td is None else
                      f'its last action in this block learns it (TD error {td:.1f})')
            self.get_logger().error(
                f'{self._name} is destroyed: no more heartbeats or moves; {learnt}')

    def _on_assignment(self, message: Assignment) -> None:
        sent = (message.sequence, time_to_seconds(message.header.stamp))
        try:
            if self._auth is not None:  # signed orders: also refuse replays
                self._auth.verify(message)
                self._order_guard.check('leader', *sent)
            standby, partition = parse_assignment(message, self._name, self._building,
                                                  self._now_s())
        except MalformedMessage as error:
            self.dropped.drop('assignment', error)
            return
        self._order_guard.accept('leader', *sent)
        self._order_partition, self._order_standby = partition, standby
        self._inputs.put(sent[1], (0, '', sent[0]), partial(self._agent.order, partition, standby))
        self.get_logger().info(f'order: {"standby" if standby else "search"} '
                               f'partition {partition} ({message.detail}), '
                               f'sequence {message.sequence}')

    def _on_companion_report(self, robot: str, message: BlockStatusMsg) -> None:
        sent = (message.sequence, time_to_seconds(message.header.stamp))
        try:
            if self._auth is not None:  # signed reports: also refuse replays
                self._auth.verify(message)
                self._report_guard.check(robot, *sent)
            block, status, confidence, _ = parse_block_status(
                message, self._building, robot, self._now_s())
        except MalformedMessage as error:
            self.dropped.drop('block_status', error)
            return
        self._report_guard.accept(robot, *sent)
        if confidence < self._agent.min_confidence:
            status = BlockStatus.UNKNOWN  # its class is not taken; its claim is
        self._inputs.put(sent[1], (2, robot, sent[0]),
                         partial(self._agent.heard, block, status, sent[1], robot,
                                 parse_claim(message, self._building)))

    def _on_team_state(self, message: TeamState) -> None:
        try:
            companions = parse_team_state(message, self._building, self._name, self._now_s())
        except MalformedMessage as error:
            self.dropped.drop('team_state', error)
            return
        self._inputs.put(time_to_seconds(message.header.stamp), (1, '', 0),
                         partial(self._agent.team, companions))

    def _beat(self, now: RosTime) -> Heartbeat | None:
        # On the heartbeat's thread: it only reads the robot's state (each read is atomic).
        if self._destroyed:
            return None
        report = self._health.report(now.nanoseconds * 1e-9)
        position = self._agent.position
        beat = self._signed(Heartbeat(
            header=Header(stamp=now.to_msg()), robot_name=self._name,
            sequence=self._sequence, health=int(report.health), energy=report.energy,
            fault=int(report.fault), partition=position[0], block=position[1],
            assigned_partition=self._order_partition,
            mode=Heartbeat.MODE_STANDBY if self._order_standby else Heartbeat.MODE_ACTIVE))
        self._sequence += 1
        if report.health is not Health.OK:
            self.get_logger().warning(f'{report.health.name.lower()}: {report.detail}',
                                      throttle_duration_sec=WARN_THROTTLE_S)
        return beat

    def _signed(self, message: Signed) -> Signed:
        return message if self._auth is None else self._auth.sign(message)

    def _diagnostic_status(self) -> DiagnosticStatus:
        saved = self._store.last_saved
        error = self._store.last_error
        level, text, values = qtable_values(
            str(self._qtable_path), saved[0] if saved else None, saved[1] if saved else 0,
            saved[2] if saved else 0, str(error) if error is not None else None)
        if self._destroyed:
            text = f'destroyed; {text}'
        return status(f'{self.get_fully_qualified_name()}: {self._name}', self._name, level,
                      text, rate_value('frames received /s', self._frames.rate(self._now_s()))
                      + [('frames received', str(self._frames.total)),
                         ('inputs late', str(self._inputs.late)),
                         ('inputs dropped', str(self._inputs.dropped))] + values
                      + drop_values(self.dropped.counts))

    def save_qtable(self) -> None:
        """Write the Q-table's changed rows now, atomically; the old file survives a crash."""
        self._store.save(self._learner, wait=True)
        if self._store.last_error is not None:
            self.get_logger().error(f'could not save the Q-table: {self._store.last_error}')

    def _save_in_background(self) -> None:
        # Copies only the changed rows here; a thread writes them (kilobytes, see qtable_store).
        if not self._store.save(self._learner):
            self.get_logger().warning('the last Q-table save is still being written; skipped')
        elif self._store.last_error is not None:
            self.get_logger().error(f'could not save the Q-table: {self._store.last_error}',
                                    throttle_duration_sec=WARN_THROTTLE_S)

    def destroy_node(self) -> None:
        """Stop the heartbeat, save the Q-table, log what was dropped, destroy the node."""
        self._heartbeat.close()
        self.save_qtable()
        if self.dropped.total:
            self.get_logger().info(self.dropped.summary())
        if self._inputs.late:
            self.get_logger().info(f'{self._inputs.late} inputs came after the step that should '
                                   'have used them (a run that may not repeat)')
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Run one member node (start it in the robot's namespace); return the exit code."""
    return run_node(MemberNode, 'member_node', 'member', MemberNode.__doc__ or '', args)
