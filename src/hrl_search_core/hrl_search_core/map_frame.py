"""
The ``map`` frame: where each block of a building is, in metres.

The building's grid lies in the x-y plane of ``map``: the block in grid cell (row, col) has
its centre at ``x = col * block_size``, ``y = -row * block_size`` (row 0 at ``y = 0``, rows
running toward -y, so +y is the robots' Straight), z up, each block ``block_size`` metres
square. The sim's PyBullet world is built in the same frame, so a pose the sim reports and
a marker the leader draws agree.
"""

from __future__ import annotations

from hrl_search_core.building import BlockId, Building

BLOCK_SIZE_M = 5.0
"""Side of one block [m], the sim's default ``WorldParams.block_size``."""


def block_centre(building: Building, block: BlockId,
                 block_size: float = BLOCK_SIZE_M) -> tuple[float, float]:
    """
    Return the (x, y) centre of a block in the ``map`` frame [m].

    :param building: the building whose grid places the block.
    :param block: (partition, block).
    :param block_size: side of one block [m].
    :raises KeyError: if the building has no such block.
    """
    row, col = building.cells[block]
    return (col * block_size, -row * block_size)
