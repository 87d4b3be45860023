"""
Checks of the team's own messages shared by leader and members: robot names, blocks, reports.

A block report (``hrl_search_msgs/BlockStatus``) is read by the leader and by every other
member (members hear each other's reports, ``hrl_search_core.member_agent``), so both
check it here. Each function raises
:class:`~hrl_search_ros.validation.MalformedMessage` naming the first bad field.
"""

from __future__ import annotations

import math

from hrl_search_core.building import BlockId, Building
from hrl_search_core.member_agent import Claim
from hrl_search_core.vocabulary import BlockStatus
from hrl_search_msgs.msg import BlockStatus as BlockStatusMsg
from hrl_search_ros.validation import check_stamp, MalformedMessage

BlockReport = tuple[BlockId, BlockStatus, float, bool]
"""A checked block report: (block, status, confidence, survivor_seen)."""


def check_robot(name: str, topic_robot: str) -> None:
    """Refuse a message that names another robot than the one whose topic it came on."""
    if name != topic_robot:
        raise MalformedMessage('robot_name', f'{name!r} on the topic of {topic_robot!r}')


def check_position(building: Building, partition: int, block: int) -> BlockId | None:
    """Return (partition, block), None for 0.0 (no block); refuse a block not in the building."""
    if partition == 0 and block == 0:
        return None
    if (partition, block) not in building.cells:
        raise MalformedMessage('partition, block',
                               f'{partition}.{block} is not a block of {building.name!r}')
    return (partition, block)


def parse_block_status(message: BlockStatusMsg, building: Building, topic_robot: str,
                       now_s: float) -> BlockReport:
    """
    Check a block report and return (block, status, confidence, survivor_seen).

    A report may be old (a restarted leader receives the reports kept for it), never from
    the future. Its claim is checked too (:func:`parse_claim`), so that leader and members
    drop the same reports.
    """
    check_robot(message.robot_name, topic_robot)
    block = check_position(building, message.partition, message.block)
    if block is None:
        raise MalformedMessage('partition, block', 'a block report must name a block')
    try:
        status = BlockStatus(message.status)
    except ValueError:
        raise MalformedMessage('status', f'{message.status} is not a STATUS_* value') from None
    confidence = float(message.confidence)
    if not 0.0 <= confidence <= 1.0:
        raise MalformedMessage('confidence', f'{confidence} is outside [0, 1]')
    check_stamp(message.header.stamp, now_s, math.inf)
    parse_claim(message, building)
    return block, status, confidence, bool(message.survivor_seen)


def parse_claim(message: BlockStatusMsg, building: Building) -> Claim | None:
    """Return the block a report claims (``claim_*``), None for 0.0; refuse another block."""
    partition, number = message.claim_partition, message.claim_block
    if (partition, number) != (0, 0) and (partition, number) not in building.cells:
        raise MalformedMessage('claim_partition, claim_block',
                               f'{partition}.{number} is not a block of {building.name!r}')
    block = None if (partition, number) == (0, 0) else (partition, number)
    if block is None:
        if message.claim_underway:
            raise MalformedMessage('claim_underway', 'true with no block claimed')
        return None
    return Claim(block, bool(message.claim_underway))
