"""
One headless mission: the team's decision code on the pure world, in sim seconds.

:func:`run_mission` is a pure function of (building, seed, policy, config): it drives the
same :class:`~hrl_search_core.team.Team`, leader policy and
:class:`~hrl_search_core.member_agent.MemberAgent` as the nodes, on the pure
:class:`~hrl_search_core.world_model.WorldModel`, with frames drawn from the
classifier's measured confusion (:mod:`.sensor_model`) instead of rendered. No ROS, no
rendering, no clock: time advances in ticks of 0.5 s (the frame period), and every
period of the live graph is a whole number of ticks. Each tick, in this order (the live
graph's order within a tick is the executor's; this one is fixed):

1. robots whose move has taken ``move_duration_s`` arrive (the world moves them);
2. every ``world_step_period_s``: a world step (fire, destruction); a destroyed robot's
   member learns it from its battery (``MemberAgent.destroyed``: the last update of its
   table) and falls silent (no frames, no heartbeats);
3. every ``frame_period_s``: each robot that sees (alive, not hung) and is not on its way
   gets a frame; its agent steps if a step is due (``MemberAgent.due``, as in the live
   member: a Stay lasts ``stay_period_s``, 0.3 s, so under the 0.5 s frames every frame
   after a Stay is one); a frame acted on is reported to the leader, whose
   :class:`Team` folds it in at its first decision at least 0.25 s later (the live
   leader's inbox, :mod:`hrl_search_core.inbox`: not the decision of the same tick);
   Stay is executed at once, any other move takes ``move_duration_s``
   (the member learns its new block when the world has moved it, as from a pose); the
   other members hear each report, with its claim, at the next frame tick (the live
   members' frames of one stamp are stepped concurrently, so a report of the same stamp
   may come too late);
4. every ``battery_period_s``: battery readings to the members;
5. every ``heartbeat_period_s`` (from the first period on): heartbeats of the live
   members to the team, then the leader's timeout check;
6. every ``decision_period_s`` (from the first period on): the leader's decision;
7. every ``team_state_period_s``: the team state (companions' partitions) to members.

Decision times (a leader decision, a member step) are CPU time of the running thread
(``time.thread_time``): on a shared machine wall time would count the scheduler's
preemptions, about one call in a hundred on a loaded two-core machine.

As in the leader node, orders come from the leader's policy and the paper's rules only
(heartbeat loss, fault, low fuel: standby; heard again: working); no hand reassignment
(a lost robot's partition is the policy's to cover, ``leader_extension``). Orders reach a
member at once. The mission ends when every survivor has been found (a member
reported seeing a survivor in a block that holds one), when every robot is lost, or at
``time_limit_s``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import time

from hrl_search_core.building import BlockId, Building
from hrl_search_core.inbox import Inbox
from hrl_search_core.member_agent import Claim, MemberAgent
from hrl_search_core.mission.sensor_model import NOISE_FRAME, SensorModel
from hrl_search_core.mission.team_policies import Leader, TeamPolicy
from hrl_search_core.team import Order, order_source, Team, TeamConfig
from hrl_search_core.vocabulary import BlockStatus, Move, RobotMode
from hrl_search_core.world_model import (
    draw_truth, dynamics_rngs, DynamicsParams, world_seeds, WorldModel)
import numpy as np
from numpy.typing import NDArray

TICK_S = 0.5
"""The runner's time step [s]: the frame period, the shortest period of the live graph."""
LATENCY_BINS_PER_DECADE = 50
"""Decision times are counted in log-spaced bins (about 5% wide) from 1 us."""
LATENCY_BINS = 6 * LATENCY_BINS_PER_DECADE
"""Bins up to 1 s."""


@dataclass(frozen=True)
class MissionConfig:
    """The live graph's timing (sim.yaml, leader.yaml, member.yaml) and the mission's truth."""

    move_duration_s: float = 8.0
    frame_period_s: float = 0.5
    world_step_period_s: float = 1.0
    battery_period_s: float = 1.0
    heartbeat_period_s: float = 0.5
    heartbeat_timeout_s: float = 2.0
    decision_period_s: float = 1.0
    team_state_period_s: float = 1.0
    time_limit_s: float = 600.0
    """Sim time after which a mission is given up [s]."""
    draw_truth: bool = False
    """True: initial fire and survivors drawn per seed (``world_model.draw_truth``);
    False: the building file's."""
    dynamics: DynamicsParams = field(default_factory=DynamicsParams)

    def ticks(self, period_s: float) -> int:
        """
        Return a period as a whole number of ticks.

        :raises ValueError: if it is not a positive multiple of :data:`TICK_S`.
        """
        n = round(period_s / TICK_S)
        if n < 1 or not math.isclose(n * TICK_S, period_s):
            raise ValueError(f'periods must be multiples of {TICK_S} s, got {period_s}')
        return n


@dataclass
class MissionResult:
    """What one mission did."""

    policy: str
    seed: int
    survivors_total: int
    survivors_found: int = 0
    time_to_all_s: float | None = None
    """Sim time the last survivor was found; None if not all were."""
    sim_time_s: float = 0.0
    exit_reason: str = 'timeout'
    robots_lost: int = 0
    energy_used: float = 0.0
    """Battery spent by the whole team [fractions of a full battery]."""
    orders_by_source: dict[str, int] = field(default_factory=dict)
    events: list[tuple[float, str, str]] = field(default_factory=list)
    """(sim time, kind, detail): fire, destroyed, found, order."""
    leader_us: NDArray[np.int64] = field(
        default_factory=lambda: np.zeros(LATENCY_BINS, dtype=np.int64))
    """Histogram of leader decision times (see :func:`latency_bin`)."""
    member_us: NDArray[np.int64] = field(
        default_factory=lambda: np.zeros(LATENCY_BINS, dtype=np.int64))
    """Histogram of member step times."""

    @property
    def all_found(self) -> bool:
        """Return True when every survivor was found."""
        return self.survivors_found == self.survivors_total


def latency_bin(seconds: float) -> int:
    """Return the histogram bin of a duration: ``floor(50 log10(us))``, clipped."""
    us = max(seconds * 1e6, 1.0)
    return min(int(math.log10(us) * LATENCY_BINS_PER_DECADE), LATENCY_BINS - 1)


def bin_us(index: int) -> float:
    """Return the upper edge of a histogram bin [us]."""
    return float(10 ** ((index + 1) / LATENCY_BINS_PER_DECADE))


class Mission:
    """
    The state of one running mission, advanced from one leader decision to the next.

    :func:`run_mission` lets the policy's leader take every decision;
    :class:`~hrl_search_core.mission.env.MissionEnv` lets a learner take them. In both,
    :meth:`advance` runs the ticks of the module docstring up to the next decision (step 6
    of a tick), the decision is taken (:meth:`decide` or :meth:`give`), and the next
    :meth:`advance` finishes that tick.

    :param building: the building (its file's truth, unless ``config.draw_truth``).
    :param seed: the mission's seed (see :func:`run_mission`).
    :param policy: the prepared team policy: its members, and its leader for :meth:`decide`.
    :param sensor: the sensor model frames are drawn from.
    :param config: timing and truth.
    """

    def __init__(self, building: Building, seed: int, policy: TeamPolicy,
                 sensor: SensorModel, config: MissionConfig) -> None:
        """Draw the mission's truth and streams; no tick has run yet."""
        self.building, self.config, self.sensor = building, config, sensor
        layout, dynamics, _ = world_seeds(seed)
        truth_seq, sensor_seq, leader_seq, members_seq = np.random.SeedSequence(
            [seed, 1]).spawn(4)
        hazards = survivors = None
        if config.draw_truth:
            hazards, survivors = draw_truth(building, np.random.default_rng(truth_seq))
        self.world = WorldModel(building, config.dynamics, hazards, survivors)
        self.rngs = dynamics_rngs(dynamics)
        self.sensor_rng = np.random.default_rng(sensor_seq)
        self.team = Team(building, TeamConfig(heartbeat_timeout_s=config.heartbeat_timeout_s))
        """The leader's picture of the team: all a leader may know."""
        self.leader: Leader = policy.make_leader(np.random.default_rng(leader_seq))
        self.agents: dict[str, MemberAgent] = {
            robot.name: policy.make_member(robot, np.random.default_rng(rng))
            for robot, rng in zip(building.robots, members_seq.spawn(len(building.robots)))}
        self.silent: set[str] = set()
        """Members that know they are destroyed."""
        self.in_transit: dict[str, tuple[int, Move]] = {}
        """Robot -> (tick it arrives, the move)."""
        self.found: set[BlockId] = set()
        self.reports: list[tuple[str, BlockId, BlockStatus, float, Claim | None]] = []
        """Block reports of the last frame tick (robot, block, class, time, claim), not yet heard
        by the other members: they hear them at the next frame tick."""
        self.leader_reports: Inbox[tuple[BlockId, BlockStatus, float, bool]] = Inbox()
        """Block reports on their way to the leader's :attr:`team` (step 3)."""
        self.result = MissionResult(policy.name, seed, len(self.world.survivors))
        c = config
        self._periods = tuple(c.ticks(period) for period in (
            c.world_step_period_s, c.frame_period_s, c.battery_period_s, c.heartbeat_period_s,
            c.decision_period_s, c.team_state_period_s))
        self._last = math.ceil(c.time_limit_s / TICK_S)
        self._tick = 0
        self._deciding = False
        self.over = False
        """True once the mission has ended (:attr:`result` is then complete)."""

    @property
    def now_s(self) -> float:
        """Return the sim time of the current tick [s]."""
        return self._tick * TICK_S

    def run(self) -> MissionResult:
        """Run to the end, the policy's leader taking every decision; return the result."""
        while self.advance():
            self.decide()
        return self.result

    def advance(self) -> bool:
        """
        Run ticks up to the next leader decision.

        :return: True at a decision (take it with :meth:`decide` or :meth:`give`); False
            once the mission is over.
        """
        if self._deciding:
            self._deciding = False
            self._finish_tick()
        while not self.over:
            self._start_tick()
            decide = self._periods[4]
            if self._tick and self._tick % decide == 0:
                for report in self.leader_reports.take(self.now_s):
                    self.team.block_report(*report)
                if any(r.last_heard_s is not None for r in self.team.robots.values()):
                    self._deciding = True
                    return True
            self._finish_tick()
        return False

    def decide(self) -> None:
        """Take the pending decision with the policy's leader (timed, as the bench reports)."""
        start = time.thread_time()
        _, orders = self.leader.decide(self.team, self.now_s)
        self.result.leader_us[latency_bin(time.thread_time() - start)] += 1
        self._send(orders, self.now_s)

    def give(self, orders: list[Order]) -> None:
        """
        Send orders already carried out on :attr:`team` (a learner's decision).

        :param orders: the orders, e.g. from ``Team.assign`` and ``Team.stand_by``.
        """
        self._send(orders, self.now_s)

    def _start_tick(self) -> None:
        """Run steps 1-5 of a tick (module docstring)."""
        tick, now = self._tick, self.now_s
        step, frame, battery, beat, _, _ = self._periods
        self._arrive(tick)
        if tick % step == 0:
            self._world_step(now)
        if tick % frame == 0:
            self._frames(tick, now)
        if tick % battery == 0:
            for name, agent in self.agents.items():
                if name not in self.silent:
                    energy = self.world.robot_state(name).energy
                    assert agent.health is not None
                    agent.health.battery(energy)
                    agent.battery(energy)
        if tick and tick % beat == 0:
            self._heartbeats(now)

    def _finish_tick(self) -> None:
        """Run step 7 of a tick and check the end of the mission; then go to the next tick."""
        result, now = self.result, self.now_s
        if self._tick % self._periods[5] == 0:
            self._team_state()
        result.sim_time_s = now
        if result.all_found:
            result.exit_reason, result.time_to_all_s = 'all survivors found', now
            self._end()
        elif len(self.silent) == len(self.agents):
            result.exit_reason = 'all robots lost'
            self._end()
        elif self._tick >= self._last:
            self._end()
        else:
            self._tick += 1

    def _end(self) -> None:
        self.over = True
        self.result.robots_lost = len(self.silent)
        self.result.energy_used = round(sum(1.0 - self.world.robot_state(n).energy
                                            for n in self.agents), 6)

    def _arrive(self, tick: int) -> None:
        for name, (arrival, move) in list(self.in_transit.items()):
            if tick >= arrival:
                del self.in_transit[name]
                self.agents[name].located(self.world.move(name, move))

    def _world_step(self, now: float) -> None:
        changed = self.world.step(self.rngs)
        for block in changed.ignited:
            self.result.events.append((now, 'fire', f'{block[0]}.{block[1]}'))
        for name in changed.destroyed:
            self.result.events.append((now, 'destroyed', name))
            self.silent.add(name)
            self.agents[name].destroyed()

    def _frames(self, tick: int, now: float) -> None:
        world, result = self.world, self.result
        reports, self.reports = self.reports, []
        for sender, block, status, sent, claim in reports:
            for name, agent in self.agents.items():
                if name != sender and name not in self.silent:
                    agent.heard(block, status, sent, sender, claim)
        for name, agent in self.agents.items():
            if (name in self.silent or name in self.in_transit or not world.sees(name)
                    or not agent.due(now)):
                continue  # as the live member: a frame is a step only when one is due
            body = world.robot_state(name)
            block = body.position
            frame = NOISE_FRAME if body.sensor_fault else self.sensor.draw(
                block in world.burning, block in world.survivors, self.sensor_rng)
            start = time.thread_time()
            outcome = agent.step(frame, now)
            result.member_us[latency_bin(time.thread_time() - start)] += 1
            if outcome.report:
                self.leader_reports.put(now, name, (outcome.block, BlockStatus(frame.status),
                                                    frame.confidence, frame.survivor_seen))
                self.reports.append((name, outcome.block, BlockStatus(frame.status), now,
                                     outcome.claim))
                if (frame.survivor_seen and outcome.block in world.survivors
                        and outcome.block not in self.found):
                    self.found.add(outcome.block)
                    result.survivors_found = len(self.found)
                    result.events.append((now, 'found', f'{outcome.block[0]}.'
                                                        f'{outcome.block[1]} by {name}'))
            if outcome.move is Move.STAY or self.config.move_duration_s == 0.0:
                agent.located(world.move(name, outcome.move))
            else:
                self.in_transit[name] = (tick + self.config.ticks(self.config.move_duration_s),
                                         outcome.move)

    def _heartbeats(self, now: float) -> None:
        for name, agent in self.agents.items():
            if name in self.silent:
                continue  # a hung robot's computer still beats; a destroyed one does not
            assert agent.health is not None
            report = agent.health.report(now)
            order = self.team.heartbeat(name, now, report.health, report.energy,
                                        agent.position)
            if order is not None:
                self._send([order], now)
        self._send(self.team.check_timeouts(now), now)

    def _send(self, orders: list[Order], now: float) -> None:
        counts = self.result.orders_by_source
        for order in orders:
            source = order_source(order.reason)
            counts[source] = counts.get(source, 0) + 1
            what = 'standby' if order.standby else f'partition {order.partition}'
            self.result.events.append((now, 'order', f'{order.robot}: {what} ({source})'))
            if order.robot not in self.silent:
                self.agents[order.robot].order(order.partition, order.standby)

    def _team_state(self) -> None:
        robots = self.team.robots.values()
        for name, agent in self.agents.items():
            if name not in self.silent:
                agent.team(tuple(r.partition for r in robots
                                 if r.name != name and r.mode is RobotMode.WORKING))


def run_mission(building: Building, seed: int, policy: TeamPolicy, sensor: SensorModel,
                config: MissionConfig | None = None) -> MissionResult:
    """
    Run one mission to its end; the result depends only on the arguments.

    :param building: the building (its file's truth, unless ``config.draw_truth``).
    :param seed: the mission's seed: the world's (as the sim's ``seed``), the truth draw,
        the sensor draws, the leader's and each member's streams.
    :param policy: the prepared team policy.
    :param sensor: the sensor model frames are drawn from.
    :param config: timing and truth; defaults to the live graph's.
    :return: what happened.
    """
    return Mission(building, seed, policy, sensor, config or MissionConfig()).run()
