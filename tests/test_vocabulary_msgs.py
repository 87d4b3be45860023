"""
The core's vocabulary (``hrl_search_core.vocabulary``) has the numbers of the ``.msg`` constants.

The nodes convert between the two by ``int()`` and the enums' constructors, so each enum
member must equal the constant of the same name, and each constant group must have no
value the enum lacks.
"""

from __future__ import annotations

import enum

from hrl_search_core.vocabulary import BlockStatus, Fault, Health, Move, Reason, RobotMode
from hrl_search_msgs.msg import (Assignment, BlockStatus as BlockStatusMsg, GroundTruth,
                                 Heartbeat, MoveCommand, RobotState, TeamState)
import pytest

CASES = [
    (BlockStatus, BlockStatusMsg, 'STATUS_', True),
    (BlockStatus, TeamState, 'PARTITION_', True),
    # The truth has no unknown block.
    (BlockStatus, GroundTruth, 'STATUS_', False),
    (Health, Heartbeat, 'HEALTH_', True),
    (Fault, Heartbeat, 'FAULT_', True),
    (RobotMode, RobotState, 'STATE_', True),
    (Reason, Assignment, 'REASON_', True),
    (Move, MoveCommand, 'ACTION_', True),
]


def _constants(message: type, prefix: str) -> dict[str, int]:
    # Field defaults show as e.g. STATUS__DEFAULT: a double underscore is no constant.
    return {name[len(prefix):]: getattr(message, name) for name in dir(message)
            if name.startswith(prefix) and name.isupper() and '__' not in name}


@pytest.mark.parametrize(('vocabulary', 'message', 'prefix', 'complete'), CASES,
                         ids=[f'{m.__name__}.{p}' for _, m, p, _ in CASES])
def test_enum_values_are_the_msg_constants(vocabulary: type[enum.IntEnum], message: type,
                                           prefix: str, complete: bool) -> None:
    constants = _constants(message, prefix)
    assert constants, f'{message.__name__} has no {prefix}* constants'
    for name, value in constants.items():
        assert vocabulary[name].value == value, (vocabulary, name)
    if complete:
        assert {member.name: member.value for member in vocabulary} == constants
