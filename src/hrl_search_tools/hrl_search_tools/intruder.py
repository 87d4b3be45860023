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

What the team accepted is read from what it did (:meth:`Intruder.accepted`): the leader's
real (key-verified) orders for a reported fault, a team state that calls a partition
hazardous where the truth has no fire (or stops calling a burning one hazardous), a member's
log of an order from the intruder, or of
a replayed order more often than the leader sent it. A control order signed with the team
key and the same detail, sent last (:meth:`Intruder.control`), must be taken: the count is
not blind.
"""

from __future__ import annotations

from collections.abc import Callable
import os
import re
from typing import Any

from hrl_search_core.building import Building
from hrl_search_msgs.msg import Assignment, BlockStatus, Heartbeat, TeamState
from hrl_search_ros.auth import TeamAuth
from hrl_search_ros.stamps import seconds_to_time
from rclpy.node import Node
from std_msgs.msg import Header

FORGED_SEQUENCE = 10**6
"""Forged messages' sequence numbers start here: ahead of any real sender's."""
DETAIL = 'intruder'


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
        self.capturing = True
        self.forged_reports: dict[int, int] = {}
        """Partition -> the status the forged reports claim for a block of it."""
        self.publishers: dict[tuple[str, str], Any] = {}
        for robot in building.robot_names:
            for topic, kind in (('heartbeat', Heartbeat), ('block_status', BlockStatus),
                                ('assignment', Assignment)):
                name = f'{ns}/{robot}/{topic}'
                self.publishers[robot, topic] = node.create_publisher(kind, name, 10)
                node.create_subscription(kind, name, self._capture(robot, topic), 10)

    def _capture(self, robot: str, topic: str) -> Callable[[Any], None]:
        def keep(message: Any) -> None:
            if self.capturing and any(message.mac):
                self.captured.setdefault((robot, topic), message)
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

    def control(self, now_s: float, robot: str, partition: int) -> None:
        """Send ``robot`` one order signed with the team key, with the intruder's detail."""
        self._send(robot, 'assignment', self.auth.sign(Assignment(
            header=Header(stamp=seconds_to_time(now_s)), robot_name=robot, partition=partition,
            mode=Assignment.MODE_ACTIVE, reason=Assignment.REASON_POLICY,
            sequence=2 * FORGED_SEQUENCE + self.rounds, detail=DETAIL)))
        self.sent -= 1  # not the intruder's

    @staticmethod
    def taken(log: str) -> list[str]:
        """Return the details of the orders a member's log says it took."""
        return re.findall(r'\]: order: \w+ partition \d+ \((.*)\)$', log, re.MULTILINE)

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
                 burning: Callable[[int], bool], member_logs: dict[str, str]) -> int:
        """
        Return how many of the intruder's messages the team acted on.

        :param orders: every order seen since the intruder began.
        :param team_states: every team state seen since the intruder began.
        :param burning: partition -> whether the truth has fire in it now.
        :param member_logs: robot -> its member's log since the intruder began.
        """
        real = {(o.robot_name, o.sequence): o for o in orders if self.signed(o)}
        count = sum(o.reason == Assignment.REASON_FAULT for o in real.values())
        for partition, status in self.forged_reports.items():
            called = [len(s.partition_status) >= partition and s.partition_status[
                partition - 1] == TeamState.PARTITION_HAZARDOUS for s in team_states]
            if status == BlockStatus.STATUS_HAZARDOUS:
                count += any(called) and not burning(partition)
            else:  # a burning partition called hazardous, then not any more
                count += bool(called) and called[0] and not all(called) and burning(partition)
        for robot, log in member_logs.items():
            taken = self.taken(log)
            count += taken.count(DETAIL)
            replayed = self.captured.get((robot, 'assignment'))
            if replayed is not None:
                sent = sum(o.robot_name == robot and o.detail == replayed.detail
                           for o in real.values())
                count += max(0, taken.count(replayed.detail) - sent)
        return count
