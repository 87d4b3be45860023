"""Member robot node: ROS glue around hrl_search_core.member_agent and the classifier."""

from __future__ import annotations

from pathlib import Path
import sys
import threading

from builtin_interfaces.msg import Time
from hrl_search_core.building import load_building
from hrl_search_core.learners import EpsilonSchedule, LearnerConfig, QLearner
from hrl_search_core.member import MemberMDP
from hrl_search_core.member_agent import DEFAULT_KNOWLEDGE_TTL_S, Frame, MemberAgent
from hrl_search_core.member_health import HealthConfig, HealthMonitor
from hrl_search_core.node_help import node_help, wants_help
from hrl_search_core.policy_cache import default_cache_dir, member_values
from hrl_search_core.qtable_io import load_qtable, QTableError, save_qtable
from hrl_search_core.vocabulary import Health, Move
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, MoveCommand, TeamState
from member_node.classifier import classify
from member_node.conversions import (
    block_status_msg, image_to_rgb, move_msg, working_partitions)
from member_node.qos import CAMERA, EVENTS, heartbeat_qos, LATCHED, REPORTS
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Header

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

    Started in the robot's namespace (``-r __ns:=/member_1``); the namespace is the robot's
    name in the building file. Each camera frame is classified into the status of the block
    the robot is in (reported on ``block_status``), folded into the member MDP state, used
    for one eq. (8) (or eq. (7)) update of the robot's own Q-table, and answered with the
    next move on ``cmd_move``. The robot keeps track of its block by applying the building's
    move rules to its own moves. A robot waits in its start block for the leader's first
    order; a robot on standby stays put and keeps its heartbeat; a robot whose battery reads
    ``present = False`` is destroyed and falls silent.
    """

    def __init__(self) -> None:
        super().__init__('member')
        declare = self.declare_parameter
        building_file = declare('building_file', '', ParameterDescriptor(
            description='Building YAML shared by sim, leader and members; '
                        'empty = the embedded paper building', read_only=True)).value
        period = declare('heartbeat_period', 0.5, _float(
            0.01, 60.0, 'Heartbeat period [s, sim time]')).value
        rule = declare('learning_rule', 'eq8', ParameterDescriptor(
            description="Online update: 'eq8' (the paper's, bootstraps on the MDP's V(s')) "
                        "or 'eq7' (Q-learning, max_a Q(s', a))", read_only=True)).value
        config = LearnerConfig(
            alpha=declare('learning_rate', 0.1, _float(
                0.001, 1.0, 'Learning rate alpha of eq. (7)/(8)')).value,
            gamma=declare('discount', 0.9, _float(0.0, 0.999, 'Discount factor gamma')).value,
            rule=rule,
            epsilon=EpsilonSchedule(start=0.0, decay_steps=0, end=declare(
                'epsilon', 0.05, _float(0.0, 1.0, 'Exploration probability per move')).value))
        health = HealthConfig(
            low_fuel_threshold=declare('low_fuel_threshold', 0.1, _float(
                0.0, 1.0, 'Charge at or below which the robot reports low fuel [0, 1]')).value,
            camera_timeout_s=declare('camera_timeout', 15.0, _float(
                0.1, 600.0, 'No camera frame for this long is a fault [s, sim time]')).value)
        min_confidence = declare('min_confidence', 0.5, _float(
            0.0, 1.0, 'Frames classified below this confidence are not acted on [0, 1]')).value
        knowledge_ttl = declare('knowledge_ttl', DEFAULT_KNOWLEDGE_TTL_S, _float(
            0.1, 1e6, 'A friendly block seen longer ago than this counts as unknown again, '
            'so the robot revisits it [s, sim time]')).value
        cache_dir = declare('cache_dir', '', ParameterDescriptor(
            description='Folder of the cached member MDP solution; '
                        'empty = $XDG_CACHE_HOME/hrl_search', read_only=True)).value
        qtable_dir = declare('qtable_dir', '', ParameterDescriptor(
            description="Folder of the robot's Q-table file <robot>.npz; "
                        'empty = <cache_dir>/qtables/<building name>', read_only=True)).value
        self._save_period_s = declare('qtable_save_period', 30.0, _float(
            1.0, 86400.0, 'Save the Q-table this often [s, sim time]; also on shutdown')).value
        seed = declare('seed', 0, ParameterDescriptor(
            description='Seed of exploration', read_only=True,
            integer_range=[IntegerRange(from_value=0, to_value=2**31 - 1)])).value

        self._name = self.get_namespace().strip('/')
        building = load_building(building_file)
        start = building.robot(self._name).start
        self._mdp = MemberMDP(building)
        cache = Path(cache_dir) if cache_dir else default_cache_dir()
        self._qtable_path = (Path(qtable_dir) if qtable_dir else
                             cache / 'qtables' / building.name) / f'{self._name}.npz'
        self._learner = self._make_learner(config, cache)
        self._health = HealthMonitor(health)
        self._agent = MemberAgent(
            self._mdp, start, self._learner, self._health,
            np.random.default_rng([seed, building.robot_names.index(self._name)]),
            min_confidence, knowledge_ttl)
        self._destroyed = False
        self._sequence = 0
        self._moves = 0
        self._save_lock = threading.Lock()
        self._saver: threading.Thread | None = None
        self.dropped_messages = 0

        self._heartbeat_pub = self.create_publisher(Heartbeat, 'heartbeat', heartbeat_qos(period))
        self._status_pub = self.create_publisher(BlockStatus, 'block_status', REPORTS)
        self._move_pub = self.create_publisher(MoveCommand, 'cmd_move', EVENTS)
        self.create_subscription(Image, 'camera/image_raw', self._on_image, CAMERA)
        self.create_subscription(BatteryState, 'battery', self._on_battery, LATCHED)
        self.create_subscription(Assignment, 'assignment', self._on_assignment, LATCHED)
        self.create_subscription(TeamState, '/leader/team_state', self._on_team_state, LATCHED)
        self._heartbeat_timer = self.create_timer(period, self._on_heartbeat_timer)
        self._save_timer = self.create_timer(self._save_period_s, self._save_in_background)
        self.get_logger().info(
            f'{self._name} ready in block {start[0]}.{start[1]}: {self._mdp.n_states:,} member '
            f'states, {rule} updates, Q-table {self._qtable_path}')

    def _make_learner(self, config: LearnerConfig, cache: Path) -> QLearner:
        """Load the robot's Q-table if it has one, else start from the member MDP solution."""
        values, solved = member_values(self._mdp, config.gamma, cache_dir=cache)
        if solved:
            self.get_logger().info(f'solved the member MDP, cached in {cache}')
        sizes = {'n_states': self._mdp.n_states, 'n_actions': self._mdp.n_actions}
        try:
            q = load_qtable(self._qtable_path, MODEL, sizes).q
            self.get_logger().info(f'reloaded Q-table {self._qtable_path}')
        except QTableError as error:
            if self._qtable_path.exists():
                self.get_logger().warning(f'not using the Q-table on disk: {error}')
            q = np.ascontiguousarray(self._mdp.q_backup(values, config.gamma))
        return QLearner(self._mdp.n_states, self._mdp.n_actions, config, q_init=q,
                        values=values)

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _drop(self, what: str, error: Exception) -> None:
        self.dropped_messages += 1
        self.get_logger().warning(f'dropped {what}: {error} ({self.dropped_messages} so far)',
                                  throttle_duration_sec=WARN_THROTTLE_S)

    def _on_image(self, message: Image) -> None:
        if self._destroyed:
            return
        stamp = message.header.stamp
        try:
            result = classify(image_to_rgb(message))
        except ValueError as error:
            self._drop('a camera frame', error)
            self._send_move(Move.STAY, stamp)
            return
        outcome = self._agent.step(Frame(result.status, result.survivor_seen, result.confidence,
                                         result.quality), self._now_s())
        if outcome.report:
            self._status_pub.publish(block_status_msg(self._name, outcome.block, result, stamp))
        self._send_move(outcome.move, stamp)

    def _send_move(self, move: Move, stamp: Time) -> None:
        # Every frame gets an answer, Stay included: the sim renders a robot's next frame
        # only after it has executed the answer to the last, so a frame always shows the
        # block the robot believes it is in.
        self._move_pub.publish(move_msg(self._name, move, self._moves, stamp))
        self._moves += 1

    def _on_battery(self, message: BatteryState) -> None:
        if not message.present and not self._destroyed:
            self._destroyed = True
            self.destroy_timer(self._heartbeat_timer)
            self.get_logger().error(f'{self._name} is destroyed: no more heartbeats or moves')
            return
        self._agent.battery(message.percentage)

    def _on_assignment(self, message: Assignment) -> None:
        if message.robot_name != self._name:
            self._drop('an assignment', ValueError(f'for {message.robot_name!r}'))
            return
        self._agent.order(message.partition, message.mode == Assignment.MODE_STANDBY)
        self.get_logger().info(f'order: {"standby" if self._agent.standby else "search"} '
                               f'partition {message.partition} ({message.detail})')

    def _on_team_state(self, message: TeamState) -> None:
        self._agent.team(working_partitions(message, self._name))

    def _on_heartbeat_timer(self) -> None:
        report = self._health.report(self._now_s())
        position = self._agent.position
        self._heartbeat_pub.publish(Heartbeat(
            header=Header(stamp=self.get_clock().now().to_msg()), robot_name=self._name,
            sequence=self._sequence, health=int(report.health), energy=report.energy,
            fault=int(report.fault), partition=position[0], block=position[1],
            assigned_partition=self._agent.assignment,
            mode=Heartbeat.MODE_STANDBY if self._agent.standby else Heartbeat.MODE_ACTIVE))
        self._sequence += 1
        if report.health is not Health.OK:
            self.get_logger().warning(f'{report.health.name.lower()}: {report.detail}',
                                      throttle_duration_sec=WARN_THROTTLE_S)

    def save_qtable(self, q: np.ndarray | None = None) -> None:
        """Write the Q-table (or the snapshot ``q``) atomically; the old file survives a crash."""
        with self._save_lock:
            self._qtable_path.parent.mkdir(parents=True, exist_ok=True)
            save_qtable(self._qtable_path, self._learner.q if q is None else q, MODEL,
                        {'n_states': self._mdp.n_states, 'n_actions': self._mdp.n_actions},
                        {'rule': self._learner.config.rule, 'robot': self._name})

    def _save_in_background(self) -> None:
        # Compressing a table of millions of rows takes seconds: write a snapshot in a thread,
        # while this (the executor's) thread goes on updating the table.
        if self._saver is None or not self._saver.is_alive():
            self._saver = threading.Thread(target=self.save_qtable,
                                           args=(self._learner.q.copy(),), daemon=True)
            self._saver.start()

    def destroy_node(self) -> None:
        """Save the Q-table, then destroy the node."""
        if self._saver is not None:
            self._saver.join()
        self.save_qtable()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """Run one member node (start it in the robot's namespace) until Ctrl-C or shutdown."""
    argv = sys.argv if args is None else args
    if wants_help(argv):
        print(node_help('member_node', 'member', MemberNode.__doc__ or '', 'member.yaml'))
        return
    rclpy.init(args=argv)
    node = MemberNode()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
