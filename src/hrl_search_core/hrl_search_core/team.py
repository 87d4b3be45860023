"""
The leader's bookkeeping of its team: who is working, who is on standby, and why.

Pure and clock-free: every method takes the current sim time in seconds, so the failure
decision follows ``/clock`` and is testable without ROS. The leader node feeds it the
heartbeats and block reports it receives and publishes what it returns.

Failure rules (docs/paper_readings.md, paper section 1 "Error Detection"): a robot is failed
(``a_i = 0``) and put on standby (``sb_i = 0``) when its heartbeats stop for the timeout,
when it reports a fault, or when it reports low or empty fuel. It is working again when a
healthy heartbeat arrives after the failure. These are the only rules: every other order
(which partition a robot searches, standby by choice) is the leader policy's
(:mod:`hrl_search_core.leader_policy`), and every order names its source
(:func:`order_source`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

from hrl_search_core.building import BlockId, Building, goal_found_at
from hrl_search_core.vocabulary import BlockStatus, Health, Reason, RobotMode

ORDER_SOURCES = {
    Reason.UNKNOWN: 'unknown', Reason.INITIAL: 'rule-initial', Reason.POLICY: 'policy',
    Reason.HEARTBEAT_LOST: 'rule-heartbeat', Reason.FAULT: 'rule-fault',
    Reason.LOW_FUEL: 'rule-low-fuel', Reason.RECOVERED: 'rule-recovered',
    Reason.REASSIGNED: 'rule-reassigned'}
"""
Source of an order by its reason: the leader's policy, or which rule of the paper.

``REASSIGNED`` is not given any more (the policy covers a lost robot's partition); it
stays in the message definition.
"""


def order_source(reason: Reason | int) -> str:
    """
    Return the source of an order with this reason: ``policy`` or ``rule-<which>``.

    :param reason: a :class:`Reason` or its value (``Assignment.REASON_*``); an unknown
        value is ``'unknown'``.
    """
    try:
        return ORDER_SOURCES[Reason(reason)]
    except ValueError:
        return 'unknown'


@dataclass(frozen=True)
class TeamConfig:
    """Tunables of the leader's failure detection."""

    heartbeat_timeout_s: float = 2.0
    """A robot not heard for this long (sim time) is failed [s]."""
    min_confidence: float = 0.5
    """Block reports below this classifier confidence are ignored [0, 1]."""

    def __post_init__(self) -> None:
        if not self.heartbeat_timeout_s > 0.0:
            raise ValueError(f'heartbeat_timeout_s must be > 0, got {self.heartbeat_timeout_s}')
        if not 0.0 <= self.min_confidence <= 1.0:
            raise ValueError(f'min_confidence must be in [0, 1], got {self.min_confidence}')


@dataclass
class RobotRecord:
    """What the leader knows of one robot."""

    name: str
    mode: RobotMode = RobotMode.UNKNOWN
    partition: int = 0
    """Assigned partition (the paper's c_i), 1-based; 0 = none yet."""
    block: BlockId | None = None
    """Last reported block."""
    energy: float = math.nan
    last_heard_s: float | None = None
    reason: str = 'never heard'
    failed: bool = False
    """The paper's a_i = 0."""


@dataclass(frozen=True)
class Order:
    """An order for one robot, to publish as an Assignment."""

    robot: str
    partition: int
    standby: bool
    reason: Reason
    detail: str


@dataclass
class Team:
    """
    The leader's picture of the team and the search: the paper's {A, B, C, G, Sb}.

    ``partition_status`` is B (index 0 = partition 1) and ``goal_achieved`` is G. A partition
    is hazardous as soon as one of its blocks is reported hazardous, friendly once a block is
    reported friendly and none hazardous. The leader does not know where survivors are: the
    building file gives how many there are (q) and where each is likely (the goal priors);
    a survivor seen in a block not reported before achieves the open goal that block's
    prior makes most likely (:func:`~hrl_search_core.building.goal_found_at`), so goal k
    of G is the goal the leader's model places in its likely partition.
    """

    building: Building
    config: TeamConfig = field(default_factory=TeamConfig)
    robots: dict[str, RobotRecord] = field(init=False)
    block_status: dict[BlockId, BlockStatus] = field(init=False)
    survivors_seen: list[BlockId] = field(init=False)
    """Blocks where a survivor was reported, in order of report."""
    goal_achieved: list[bool] = field(init=False)
    """Goal status (G), one per goal of the building's priors."""

    def __post_init__(self) -> None:
        self.robots = {robot.name: RobotRecord(robot.name, partition=robot.start[0])
                       for robot in self.building.robots}
        self.block_status = {block: BlockStatus.UNKNOWN for block in self.building.blocks}
        self.survivors_seen = []
        self.goal_achieved = [False] * self.building.n_goals

    @property
    def partition_status(self) -> list[BlockStatus]:
        """Status of each partition (B), index 0 = partition 1."""
        statuses = [BlockStatus.UNKNOWN] * self.building.n_partitions
        for (partition, _), status in self.block_status.items():
            seen = statuses[partition - 1]
            if status is BlockStatus.HAZARDOUS or (status is BlockStatus.FRIENDLY
                                                   and seen is BlockStatus.UNKNOWN):
                statuses[partition - 1] = status
        return statuses

    def heartbeat(self, name: str, now_s: float, health: Health, energy: float,
                  position: BlockId | None) -> Order | None:
        """
        Record a heartbeat; return an order if it changes the robot's standing.

        :param name: robot name (must be one of the building's robots).
        :param now_s: sim time the heartbeat was received [s].
        :param health: the robot's reported health.
        :param energy: remaining charge [0, 1], NaN if unknown.
        :param position: reported block, or None if unknown.
        :return: a standby order (fault, low fuel) or a recovery order, else None.
        :raises KeyError: for a robot the building does not name.
        """
        robot = self.robots[name]
        robot.last_heard_s = now_s
        robot.energy = energy
        robot.block = position
        if health in (Health.FAULT, Health.LOW_FUEL):
            reason = Reason.FAULT if health is Health.FAULT else Reason.LOW_FUEL
            detail = 'reported a fault' if health is Health.FAULT else 'reported low fuel'
            return self._fail(robot, reason, detail)
        if robot.failed or robot.mode is RobotMode.UNKNOWN:
            was_unknown = robot.mode is RobotMode.UNKNOWN
            robot.failed = False
            robot.mode = RobotMode.WORKING
            robot.reason = 'heard' if was_unknown else 'heard again'
            return Order(name, robot.partition, False,
                         Reason.INITIAL if was_unknown else Reason.RECOVERED, robot.reason)
        return None

    def adopt(self, name: str, partition: int, standby: bool) -> bool:
        """
        Take a robot's standing from its heartbeat: how a restarted leader rebuilds the team.

        A robot not heard since this leader started that reports an assignment (from an
        earlier leader) keeps it: its partition and mode are recorded as reported, so its
        first heartbeat gives no order and its work is not undone. A robot that reports
        standby stays on standby (the leader cannot tell a policy standby from a failure it
        did not see) until the policy or a fault changes it.

        :param name: robot name (one of the building's robots).
        :param partition: the partition the robot reports it was assigned, 1-based; 0 = none.
        :param standby: the robot reports it is on standby.
        :return: True if the robot's standing was adopted.
        """
        robot = self.robots[name]
        if robot.mode is not RobotMode.UNKNOWN or not 0 < partition <= self.building.n_partitions:
            return False
        robot.partition = partition
        robot.mode = RobotMode.STANDBY if standby else RobotMode.WORKING
        robot.reason = f'adopted {"standby" if standby else "working"} from its heartbeat'
        return True

    def check_timeouts(self, now_s: float) -> list[Order]:
        """
        Fail every working robot not heard for the heartbeat timeout.

        :param now_s: current sim time [s].
        :return: one standby order per newly failed robot.
        """
        orders = []
        for robot in self.robots.values():
            if robot.failed or robot.last_heard_s is None:
                continue
            silent = now_s - robot.last_heard_s
            if silent >= self.config.heartbeat_timeout_s:
                orders.append(self._fail(robot, Reason.HEARTBEAT_LOST,
                                         f'no heartbeat for {silent:.1f} s'))
        return [order for order in orders if order is not None]

    def _fail(self, robot: RobotRecord, reason: Reason, detail: str) -> Order | None:
        if robot.failed:
            return None
        robot.failed = True
        robot.mode = RobotMode.STANDBY
        robot.reason = detail
        return Order(robot.name, robot.partition, True, reason, detail)

    def block_report(self, block: BlockId, status: BlockStatus, confidence: float,
                     survivor_seen: bool) -> bool:
        """
        Fold one member's block report into B and G; return True if either changed.

        A survivor seen in a block not reported before achieves the open goal most likely
        there (goals by place). Reports below ``min_confidence`` are ignored.

        :raises KeyError: if the block is not in the building.
        """
        if block not in self.block_status:
            raise KeyError(f'block {block} is not in building {self.building.name!r}')
        if confidence < self.config.min_confidence or status is BlockStatus.UNKNOWN:
            return False
        changed = self.block_status[block] is not status
        self.block_status[block] = status
        if survivor_seen and block not in self.survivors_seen:
            goal = goal_found_at(self.building, block, self.goal_achieved)
            if goal is not None:
                self.survivors_seen.append(block)
                self.goal_achieved[goal] = True
                changed = True
        return changed

    def working_in(self, partition: int) -> list[str]:
        """Return the working robots assigned to ``partition``, in building order."""
        return [r.name for r in self.robots.values()
                if not r.failed and r.mode is RobotMode.WORKING and r.partition == partition]

    def assign(self, name: str, partition: int) -> None:
        """Record that ``name`` now searches ``partition`` (1-based), active."""
        if not 1 <= partition <= self.building.n_partitions:
            raise ValueError(f'partition {partition} is not in 1..{self.building.n_partitions}')
        robot = self.robots[name]
        robot.partition = partition
        if not robot.failed and robot.mode is RobotMode.STANDBY:
            robot.mode = RobotMode.WORKING
            robot.reason = 'active again'

    def stand_by(self, name: str, detail: str) -> Order:
        """Put a working robot on standby by order (``sb_i = 0``, ``a_i`` stays 1)."""
        robot = self.robots[name]
        robot.mode = RobotMode.STANDBY
        robot.reason = detail
        return Order(name, robot.partition, True, Reason.POLICY, detail)
