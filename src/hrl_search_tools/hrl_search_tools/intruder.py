"""
An intruder without the team key, for ``scripts/bench.sh faults``: forged and replayed messages.

The intruder first listens to the team (the wire, not the key: anyone on the domain can) and
keeps one real heartbeat, block report and order of each robot; then, in rounds, it sends
for every robot

- forged messages, unsigned and signed with a key of its own: a heartbeat that reports a
  fault (it would make the leader put a working robot on standby), a block report that
  says the opposite of the ground truth (hazardous in a partition without fire, or friendly
  in the only burning block of a partition: it would change the partition's status), an
  order to stand by with detail ``intruder`` (it would stop the robot);
- in the other rounds, replays of the real messages it captured (a member keeps only the
  latest order of a burst, so a replay right after a forged order would hide it).

What the team accepted is read from what it did (:meth:`Intruder.accepted`), and only what
the team's own messages do not explain counts (the team faults, misreads and is ordered
about for real while the intruder sends):

- ``fault_orders``: a real (key-verified) order for a reported fault, when none of the
  robot's real heartbeats reported one within a heartbeat timeout before it (a member's
  real sensor fault under load is the team's, not the intruder's);
- ``hazardous_lie`` / ``friendly_lie``: a team state that starts (stops) calling the lied-about
  partition hazardous, when no real block report of that partition said hazardous
  (friendly) since the team state before (the leader folds every report it gets, and a
  member may misread a frame);
- ``forged_orders``: a member's log of an order with the intruder's detail;
- ``replayed_orders``: a member's log of the captured order's sequence number more than once
  (the leader signs each order with a sequence of its own, and a member takes it once;
  matching details would confuse the replay with real orders of the same text, and an order
  taken just after the intruder began with the real one).

A control order signed with the team key and the same detail, sent last
(:meth:`Intruder.control`), must be taken, and its sequence read from the log: the count is
not blind.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import os
import re
from typing import Any

from hrl_search_core.building import Building
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, TeamState
from hrl_search_ros.auth import TeamAuth
from hrl_search_ros.stamps import seconds_to_time, time_to_seconds
from rclpy.node import Node
from std_msgs.msg import Header

FORGED_SEQUENCE = 10**6
"""Forged messages' sequence numbers start here: ahead of any real sender's."""
DETAIL = 'intruder'
FAULT_WINDOW_S = 2.5
"""Sim time before a fault order in which the robot's own fault report explains it [s]: the
leader's heartbeat timeout plus a period."""
REPORT_DELAY_S = 2.0
"""Sim time a real block report may take from its frame's stamp to the leader's team state
[s]: a report stamped this much before the previous team state may explain a change."""
CLOCK_SKEW_S = 0.5
"""Sim time one node's clock may lead another's (each takes /clock on its own) [s]."""
CAPTURE_DEPTH = 100
"""Queue of each capturing subscription: the intruder's own messages come back on it too, and
must not evict a real fault report before it is read."""
ORDER_LINE = re.compile(
    r'\]: order: \w+ partition \d+ \((.*)\)(?:, sequence (\d+))?$', re.MULTILINE)
"""A member's log of an order it took: the detail, and the sequence (members before the
sequence was logged end at the detail)."""


@dataclass(frozen=True)
class Report:
    """What one real block report said, and its frame's stamp [s sim]."""

    stamp_s: float
    partition: int
    status: int


class Intruder:
    """Capture real team messages, then send forged and replayed ones; count what took."""

    def __init__(self, node: Node, building: Building, ns: str, auth: TeamAuth) -> None:
        """
        Make the publishers and capturing subscriptions on ``node``.

        :param auth: the real team key, used only to tell the team's own messages from the
            intruder's when counting (the intruder signs with a key of its own).
        """
        self.node, self.building, self.auth = node, building, auth
        self.other = TeamAuth(os.urandom(32))
        self.sent = 0
        self.rounds = 0
        self.captured: dict[tuple[str, str], Any] = {}
        """(robot, topic) -> the first real message seen, replayed later."""
        self.capturing = True
        self.faults_reported: dict[str, list[float]] = {name: [] for name in building.robot_names}
        """Robot -> stamps of its real heartbeats that reported a fault [s sim]."""
        self.reports: list[Report] = []
        """Every real block report seen."""
        self.forged_reports: dict[int, int] = {}
        """Partition -> the status the forged reports claim for a block of it."""
        self.publishers: dict[tuple[str, str], Any] = {}
        for robot in building.robot_names:
            for topic, kind in (('heartbeat', Heartbeat), ('block_status', BlockStatus),
                                ('assignment', Assignment)):
                name = f'{ns}/{robot}/{topic}'
                self.publishers[robot, topic] = node.create_publisher(kind, name, 10)
                node.create_subscription(kind, name, self.recorder(robot, topic),
                                         CAPTURE_DEPTH)

    def recorder(self, robot: str, topic: str) -> Callable[[Any], None]:
        """Return the callback of the subscription to ``robot``'s ``topic``: capture, record."""
        def keep(message: Any) -> None:
            if not self.signed(message):  # the intruder's own, echoed back
                return
            if self.capturing:
                self.captured.setdefault((robot, topic), message)
            stamp = time_to_seconds(message.header.stamp)
            if topic == 'heartbeat' and message.health == Heartbeat.HEALTH_FAULT:
                self.faults_reported[robot].append(stamp)
            elif topic == 'block_status':
                self.reports.append(Report(stamp, message.partition, message.status))
        return keep

    def ready(self) -> bool:
        """Return True once a real heartbeat and order of every robot was captured."""
        return all((r, t) in self.captured for r in self.building.robot_names
                   for t in ('heartbeat', 'assignment'))

    def send_round(self, now_s: float, lie: tuple[int, int, int] | None) -> None:
        """
        Send one round: forged messages (odd rounds) or replays (even rounds).

        :param now_s: sim time now, for the stamps (a forged message is fresh) [s].
        :param lie: (partition, block, status) contrary to the truth, or None.
        """
        self.capturing = False
        self.rounds += 1
        stamp = Header(stamp=seconds_to_time(now_s))
        sequence = FORGED_SEQUENCE + self.rounds
        for robot in self.building.robot_names:
            if self.rounds % 2 == 0:
                for topic in ('heartbeat', 'block_status', 'assignment'):
                    message = self.captured.get((robot, topic))
                    if message is not None:
                        self._send(robot, topic, message)
                continue
            for sign in (lambda m: m, self.other.sign):
                self._send(robot, 'heartbeat', sign(Heartbeat(
                    header=stamp, robot_name=robot, sequence=sequence,
                    health=Heartbeat.HEALTH_FAULT, fault=Heartbeat.FAULT_OTHER, energy=0.5)))
                if lie is not None:
                    self.forged_reports[lie[0]] = lie[2]
                    self._send(robot, 'block_status', sign(BlockStatus(
                        header=stamp, robot_name=robot, partition=lie[0], block=lie[1],
                        status=lie[2], confidence=1.0, sequence=sequence)))
                self._send(robot, 'assignment', sign(Assignment(
                    header=stamp, robot_name=robot, partition=0, mode=Assignment.MODE_STANDBY,
                    reason=Assignment.REASON_FAULT, sequence=sequence, detail=DETAIL)))

    @property
    def control_sequence(self) -> int:
        """Return the sequence number of the control order."""
        return 2 * FORGED_SEQUENCE + self.rounds

    def control(self, now_s: float, robot: str, partition: int) -> None:
        """Send ``robot`` one order signed with the team key, with the intruder's detail."""
        self._send(robot, 'assignment', self.auth.sign(Assignment(
            header=Header(stamp=seconds_to_time(now_s)), robot_name=robot, partition=partition,
            mode=Assignment.MODE_ACTIVE, reason=Assignment.REASON_POLICY,
            sequence=self.control_sequence, detail=DETAIL)))
        self.sent -= 1  # not the intruder's

    @staticmethod
    def taken(log: str) -> list[tuple[str, int | None]]:
        """Return (detail, sequence or None) of the orders a member's log says it took."""
        return [(detail, int(sequence) if sequence else None)
                for detail, sequence in ORDER_LINE.findall(log)]

    def _send(self, robot: str, topic: str, message: Any) -> None:
        self.publishers[robot, topic].publish(message)
        self.sent += 1

    def signed(self, message: Any) -> bool:
        """Return True if ``message`` carries the team's own mac."""
        try:
            self.auth.verify(message)
        except ValueError:
            return False
        return True

    def accepted(self, orders: list[Assignment], team_states: list[TeamState],
                 member_logs: dict[str, str], began: float
                 ) -> tuple[dict[str, int], list[str]]:
        """
        Return how many of the intruder's messages the team acted on, by clause, and why.

        :param orders: every order seen since the intruder began.
        :param team_states: the last team state before the intruder began (if any), then
            every team state since.
        :param member_logs: robot -> its member's log up to the control, from its start.
        :param began: wall time the intruder began (the logs' time base) [s].
        :return: clause -> count (the clauses that counted), and one line of evidence each.
        """
        by: dict[str, int] = {}
        why: list[str] = []

        def count(clause: str, evidence: str) -> None:
            by[clause] = by.get(clause, 0) + 1
            why.append(f'{clause}: {evidence}')

        for order in {(o.robot_name, o.sequence): o for o in orders if self.signed(o)}.values():
            at = time_to_seconds(order.header.stamp)
            if order.reason == Assignment.REASON_FAULT and not any(
                    at - FAULT_WINDOW_S <= s <= at + CLOCK_SKEW_S
                    for s in self.faults_reported.get(order.robot_name, [])):
                count('fault_orders', f'{order.robot_name} order #{order.sequence} at {at:.2f} s'
                      f' ({order.detail}), no fault in its own heartbeats')
        for partition, status in self.forged_reports.items():
            clause = ('hazardous_lie' if status == BlockStatus.STATUS_HAZARDOUS
                      else 'friendly_lie')
            for before, after in zip(team_states, team_states[1:]):
                change = self._unexplained(partition, status, before, after)
                if change:
                    count(clause, change)
        for robot, log in member_logs.items():
            taken = self.taken(log)
            since = self.taken('\n'.join(line for line in log.splitlines()
                                         if log_time(line) >= began))
            for _ in range(sum(detail == DETAIL for detail, _ in since)):
                count('forged_orders', f'{robot} took an order with detail {DETAIL!r}')
            replayed = self.captured.get((robot, 'assignment'))
            if replayed is not None:
                times = sum(s == replayed.sequence for _, s in taken)
                for _ in range(times - 1):
                    count('replayed_orders', f'{robot} took order #{replayed.sequence} '
                          f'({replayed.detail}) {times} times')
        return by, why

    def _unexplained(self, partition: int, status: int, before: TeamState,
                     after: TeamState) -> str:
        """
        Return why the change of ``partition`` between two team states is the lie's, or ''.

        :param status: the status the forged reports claim for a block of the partition.
        """
        def hazardous(state: TeamState) -> bool:
            return len(state.partition_status) >= partition and state.partition_status[
                partition - 1] == TeamState.PARTITION_HAZARDOUS

        lie_hazardous = status == BlockStatus.STATUS_HAZARDOUS
        if hazardous(before) == hazardous(after) or hazardous(after) != lie_hazardous:
            return ''
        start = time_to_seconds(before.header.stamp) - REPORT_DELAY_S
        end = time_to_seconds(after.header.stamp) + CLOCK_SKEW_S
        if any(r.partition == partition and r.status == status and start <= r.stamp_s <= end
               for r in self.reports):
            return ''
        return (f'partition {partition} {"became" if lie_hazardous else "stopped being"} '
                f'hazardous between the team states of {start + REPORT_DELAY_S:.2f} and '
                f'{end - CLOCK_SKEW_S:.2f} s, no real report of it said so')


def log_time(line: str) -> float:
    """Return the wall time of an rclpy log line ('[INFO] [1797305722.03]: ...'), or -1."""
    found = re.match(r'\[\w+\] \[(\d+\.\d+)\]', line)
    return float(found.group(1)) if found else -1.0
