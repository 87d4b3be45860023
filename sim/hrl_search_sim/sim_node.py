"""Sim node: ROS glue around hrl_search_sim.world, and the owner of /clock."""

from __future__ import annotations

from functools import partial
import heapq
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from hrl_search_core.building import Building
from hrl_search_core.inbox import INPUT_DELAY_S
from hrl_search_core.vocabulary import Move
from hrl_search_msgs.msg import GroundTruth, MoveCommand
from hrl_search_msgs.srv import InjectFault
from hrl_search_ros.diagnostics import (
    Diagnostics, drop_values, OK, rate_value, RateMeter, status)
from hrl_search_ros.live_parameters import LiveParameters
from hrl_search_ros.qos import CAMERA, CLOCK, COMMANDS, LATCHED, LATEST
from hrl_search_ros.runner import building_from_parameter, run_node
from hrl_search_ros.stamps import seconds_to_time, time_to_seconds
from hrl_search_ros.validation import DropCounter, MalformedMessage
from hrl_search_sim.conversions import (
    battery_to_msg, image_to_msg, parse_move, pose_msg, truth_to_msg)
from hrl_search_sim.world import BurningBuildingWorld, SensorFault, WorldParams
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.publisher import Publisher
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import BatteryState, Image
from std_msgs.msg import Bool


CLOCK_WAIT_LIMIT_S = 60.0
"""The longest wall time sim time waits for ``wait_for_clock_subscribers``."""


def _float(low: float, high: float, description: str, read_only: bool = True
           ) -> ParameterDescriptor:
    return ParameterDescriptor(
        description=description, read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high)])


def _int(low: int, high: int, description: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=description, read_only=True,
                               integer_range=[IntegerRange(from_value=low, to_value=high)])


class SimNode(Node):
    """
    Run the burning building: the clock, cameras, batteries, moves, fire, faults, truth.

    Topics are relative to the sim's namespace: ``clock`` (``/clock`` in the root namespace;
    a team in ``/team_a`` remaps its nodes' ``/clock`` to ``/team_a/clock``), each robot's
    ``<robot>/camera/image_raw``, ``<robot>/battery``, ``<robot>/destroyed`` (latched
    ``std_msgs/Bool``, true once the robot is destroyed: what its own computer would learn
    from its hardware), ``<robot>/pose`` (``geometry_msgs/PoseStamped`` in ``map``: the
    centre of the robot's block, every ``pose_period`` and at each arrival, as a
    localisation would report it) and ``<robot>/cmd_move``, and the sim's own
    ``~/ground_truth`` and ``~/inject_fault`` service. With ``wait_for_clock_subscribers``
    N, sim time stays 0 (repeated on ``clock``) until N subscriptions have matched the
    clock: the team, loaded and connected, starts with the fire (``scripts/demo.sh``).

    The cameras run on their own period, answered or not (a member steps once per block);
    a robot on its way between blocks sends no frames and arrives ``move_duration`` after
    its move command starts: its pose then jumps to the new block's centre. A command
    starts ``command_delay`` after its stamp (the frame it answers), or when it comes if
    that is later: the robots' reaction time is fixed, not the team's delivery time, so a
    seed's run repeats on a loaded machine (``hrl_search_core.inbox``).
    """

    def __init__(self) -> None:
        """Declare parameters, build the world, wire topics and the tick timer."""
        super().__init__('sim')
        declare = self.declare_parameter
        building_file = declare('building_file', '', ParameterDescriptor(
            description='Building YAML shared by sim, leader and members; '
                        'empty = the embedded paper building', read_only=True)).value
        params = WorldParams(
            camera_width=declare('camera_width', 160, _int(8, 4096, 'Camera width [px]')).value,
            camera_height=declare('camera_height', 120,
                                  _int(8, 4096, 'Camera height [px]')).value,
            destroy_probability=declare('destroy_probability', 0.02, _float(
                0.0, 1.0, 'Chance per world step that a robot in a burning block is '
                'destroyed [0, 1]')).value,
            energy_per_move=declare('energy_per_move', 0.01, _float(
                0.0, 1.0, 'Battery spent per move [fraction of full]')).value,
            energy_per_stay=declare('energy_per_stay', 0.002, _float(
                0.0, 1.0, 'Battery spent per Stay [fraction of full]')).value,
            distractor_density=declare('distractor_density', 0.4, _float(
                0.0, 1.0, 'Chance a friendly block holds each kind of distractor [0, 1]')).value,
            seed=declare('seed', 0, _int(0, 2**31 - 1, 'Seed of layout, fire and faults')).value)
        self._real_time_factor = declare('real_time_factor', 2.0, _float(
            0.05, 100.0, 'Sim seconds per wall second (lower it on a slow machine) [1]',
            read_only=False)).value
        self._tick_s = declare('tick_period', 0.02, _float(
            0.001, 1.0, 'Wall time between /clock ticks [s]')).value
        self._camera_period_s = declare('camera_period', 0.5, _float(
            0.01, 60.0, 'Sim time between two frames of each camera [s]', read_only=False)).value
        self._step_period_s = declare('world_step_period', 1.0, _float(
            0.01, 600.0, 'Sim time between world steps (fire spread, destruction) [s]')).value
        self._battery_period_s = declare('battery_period', 1.0, _float(
            0.01, 600.0, 'Sim time between battery reports [s]', read_only=False)).value
        self._move_duration_s = declare('move_duration', 8.0, _float(
            0.0, 600.0, 'Sim time a robot takes to drive into the next block; its camera '
            'sends no frames on the way [s]', read_only=False)).value
        self._pose_period_s = declare('pose_period', 0.5, _float(
            0.01, 60.0, "Sim time between two reports of each robot's pose (one more at "
            'each arrival) [s]', read_only=False)).value
        self._command_delay_s = declare('command_delay', INPUT_DELAY_S, _float(
            0.0, 10.0, 'A move command starts this long after its stamp (the frame it '
            'answers), or when it comes if later: a fixed reaction time, so that a '
            "seed's run repeats [s, sim time]", read_only=False)).value
        self._clock_subscribers = declare('wait_for_clock_subscribers', 0, _int(
            0, 10_000, 'Hold sim time at 0 until this many subscriptions have matched '
            f'/clock, at most {CLOCK_WAIT_LIMIT_S:.0f} s of wall time; 0 = run at once')).value
        self._waiting_since = time.monotonic()

        self._building: Building = building_from_parameter(building_file)
        self._world = BurningBuildingWorld(self._building, params)
        self._names = self._building.robot_names
        self._sim_time_s = 0.0
        self._next_frame_s = self._next_step_s = self._next_battery_s = self._next_pose_s = 0.0
        self._block_size = params.block_size
        self._moves = dict.fromkeys(self._names, 0)
        self._in_transit: dict[str, tuple[float, Move]] = {}
        """Robot -> (sim time it arrives, the move it is making)."""
        self._commands: list[tuple[float, int, str, Move]] = []
        """Heap of commands waiting to start: (start sim time, arrival count, robot, move)."""
        self._commands_in = 0
        self._commands_late = 0
        """Commands that came after their start time (started when they came)."""
        self._truth_dirty = True
        self.dropped = DropCounter(self.get_logger())
        self._frames = RateMeter()
        """Camera frames sent (all robots), per second of sim time."""

        self._clock_pub = self.create_publisher(ClockMsg, 'clock', CLOCK)
        self._truth_pub = self.create_publisher(GroundTruth, '~/ground_truth', LATCHED)
        self._image_pubs: dict[str, Publisher] = {}
        self._battery_pubs: dict[str, Publisher] = {}
        self._destroyed_pubs: dict[str, Publisher] = {}
        self._pose_pubs: dict[str, Publisher] = {}
        for name in self._names:
            self._image_pubs[name] = self.create_publisher(
                Image, f'{name}/camera/image_raw', CAMERA)
            self._battery_pubs[name] = self.create_publisher(
                BatteryState, f'{name}/battery', LATCHED)
            self._destroyed_pubs[name] = self.create_publisher(
                Bool, f'{name}/destroyed', LATCHED)
            self._destroyed_pubs[name].publish(Bool(data=False))
            self._pose_pubs[name] = self.create_publisher(PoseStamped, f'{name}/pose', LATEST)
            self.create_subscription(MoveCommand, f'{name}/cmd_move',
                                     partial(self._on_move, name), COMMANDS)
        self._fault_srv = self.create_service(InjectFault, '~/inject_fault', self._on_fault)
        self._diagnostics = Diagnostics(self, self._diagnostic_status)
        # Read on every tick, so a new value takes effect on the next one.
        self._live = LiveParameters(self, {
            name: partial(setattr, self, attribute) for name, attribute in (
                ('real_time_factor', '_real_time_factor'), ('camera_period', '_camera_period_s'),
                ('battery_period', '_battery_period_s'), ('move_duration', '_move_duration_s'),
                ('pose_period', '_pose_period_s'), ('command_delay', '_command_delay_s'))})
        # The sim makes sim time, so its own timer runs on the steady wall clock.
        self._tick_timer = self.create_timer(
            self._tick_s, self._on_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f'world {self._building.name!r}: {len(self._building.blocks)} blocks, '
            f'{len(self._names)} robots, {self._world.body_count} bodies, seed {params.seed}; '
            f'{self._real_time_factor}x real time, frames every {self._camera_period_s} s')

    def _stamp(self) -> Time:
        return seconds_to_time(self._sim_time_s)

    def _waiting(self) -> bool:
        """Return True while sim time waits for the clock's subscribers (logged once)."""
        if not self._clock_subscribers:
            return False
        matched = self._clock_pub.get_subscription_count()
        waited = time.monotonic() - self._waiting_since
        if matched < self._clock_subscribers and waited < CLOCK_WAIT_LIMIT_S:
            return True
        log = self.get_logger().info if matched >= self._clock_subscribers else \
            self.get_logger().warning
        log(f'sim time runs: {matched} of {self._clock_subscribers} clock subscribers '
            f'after {waited:.1f} s')
        self._clock_subscribers = 0
        return False

    def _on_tick(self) -> None:
        if self._waiting():  # time 0 again, for every node that joins meanwhile
            self._clock_pub.publish(ClockMsg(clock=self._stamp()))
            return
        self._sim_time_s += self._tick_s * self._real_time_factor
        stamp = self._stamp()
        self._clock_pub.publish(ClockMsg(clock=stamp))
        self._arrive()
        self._start_commands()
        if self._sim_time_s >= self._next_pose_s:
            self._next_pose_s += self._pose_period_s
            for name in self._names:
                self._publish_pose(name)
        if self._sim_time_s >= self._next_step_s:
            self._next_step_s += self._step_period_s
            self._world_step()
        if self._sim_time_s >= self._next_frame_s:
            self._next_frame_s += self._camera_period_s
            self._publish_frames()
        if self._sim_time_s >= self._next_battery_s:
            self._next_battery_s += self._battery_period_s
            self._publish_batteries()
        if self._truth_dirty:
            self._truth_pub.publish(truth_to_msg(self._world.ground_truth(), self._moves, stamp))
            self._truth_dirty = False

    def _world_step(self) -> None:
        result = self._world.step()
        for block in result.ignited:
            self.get_logger().info(f'fire spreads to block {block[0]}.{block[1]}')
        for name in result.destroyed:
            self.get_logger().warning(f'{name} destroyed by fire')
            self._publish_destroyed(name)
        self._truth_dirty = True

    def _arrive(self) -> None:
        for name, (arrival_s, move) in list(self._in_transit.items()):
            if self._sim_time_s >= arrival_s:
                del self._in_transit[name]
                self._world.move(name, move)
                self._truth_dirty = True
                self._publish_pose(name)

    def _publish_frames(self) -> None:
        stamp = self._stamp()
        for name in self._names:
            if self._world.model.sees(name) and name not in self._in_transit:
                self._frames.tick(self._sim_time_s)
                self._image_pubs[name].publish(
                    image_to_msg(self._world.render(name), stamp, f'{name}/camera'))

    def _publish_batteries(self) -> None:
        stamp = self._stamp()
        for name in self._names:
            self._battery_pubs[name].publish(
                battery_to_msg(self._world.robot_state(name), stamp, name))

    def _publish_pose(self, name: str) -> None:
        state = self._world.robot_state(name)
        if state.alive:  # a wreck reports nothing
            self._pose_pubs[name].publish(pose_msg(
                self._building, state.position, self._stamp(), self._block_size))

    def _publish_destroyed(self, name: str) -> None:
        self._destroyed_pubs[name].publish(Bool(data=True))
        self._battery_pubs[name].publish(
            battery_to_msg(self._world.robot_state(name), self._stamp(), name))

    def _on_move(self, robot: str, message: MoveCommand) -> None:
        try:
            move = parse_move(message, robot, self._sim_time_s)
        except MalformedMessage as error:
            self.dropped.drop('cmd_move', error, robot)
            return
        start_s = time_to_seconds(message.header.stamp) + self._command_delay_s
        if start_s < self._sim_time_s:
            self._commands_late += 1
        heapq.heappush(self._commands, (max(start_s, self._sim_time_s), self._commands_in,
                                        robot, move))
        self._commands_in += 1

    def _start_commands(self) -> None:
        while self._commands and self._commands[0][0] <= self._sim_time_s:
            _, _, robot, move = heapq.heappop(self._commands)
            self._start(robot, move)

    def _start(self, robot: str, move: Move) -> None:
        if not self._world.model.sees(robot) or robot in self._in_transit:
            return  # a hung robot executes nothing; one on its way finishes its move first
        self._moves[robot] += 1
        if move is Move.STAY or self._move_duration_s == 0.0:
            self._world.move(robot, move)
            self._truth_dirty = True
            self._publish_pose(robot)
        else:
            self._in_transit[robot] = (self._sim_time_s + self._move_duration_s, move)

    def _diagnostic_status(self) -> DiagnosticStatus:
        return status(f'{self.get_fully_qualified_name()}: world', 'sim', OK,
                      f'sim time {self._sim_time_s:.1f} s',
                      rate_value('frames sent /s', self._frames.rate(self._sim_time_s))
                      + [('frames sent', str(self._frames.total)),
                         ('commands late', str(self._commands_late)),
                         ('sim time', f'{self._sim_time_s:.2f} s')]
                      + drop_values(self.dropped.counts))

    def _on_fault(self, request: InjectFault.Request,
                  response: InjectFault.Response) -> InjectFault.Response:
        robot, fault = request.robot_name, request.fault
        if robot not in self._moves:
            response.success, response.message = False, f'no robot {robot!r}'
            return response
        if fault == InjectFault.Request.FAULT_DESTROY:
            self._world.destroy(robot)
            self._publish_destroyed(robot)
        elif fault == InjectFault.Request.FAULT_FREEZE:
            self._world.freeze(robot)
        elif fault == InjectFault.Request.FAULT_DRAIN_BATTERY:
            self._world.drain_battery(robot)
        elif fault == InjectFault.Request.FAULT_SENSOR:
            self._world.sensor_fault(robot, SensorFault.NOISE)
        else:
            response.success, response.message = False, f'unknown fault {fault}'
            return response
        self._publish_batteries()
        self._truth_dirty = True
        response.success, response.message = True, f'fault {fault} injected into {robot}'
        self.get_logger().warning(response.message)
        return response

    def destroy_node(self) -> None:
        """Close the PyBullet client with the node; log what was dropped."""
        self._world.close()
        if self.dropped.total:
            self.get_logger().info(self.dropped.summary())
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Run the sim node until Ctrl-C or shutdown; return the exit code."""
    return run_node(SimNode, 'hrl_search_sim', 'sim', SimNode.__doc__ or '', args)
