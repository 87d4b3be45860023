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
MAP_FRAME = 'map'
"""The ``frame_id`` of every pose, goal and marker in the building's frame."""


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


def block_at(building: Building, x: float, y: float, tolerance: float,
             block_size: float = BLOCK_SIZE_M) -> BlockId | None:
    """
    Return the block whose centre is within ``tolerance`` of (x, y) in ``map``, else None.

    A robot is *in* a block when it stands at the block's centre (where a move ends);
    on its way between two centres it is in none.

    :param x: position along ``map`` x [m].
    :param y: position along ``map`` y [m].
    :param tolerance: how far from a centre still counts as at it [m].
    :param block_size: side of one block [m].
    """
    row, col = round(-y / block_size), round(x / block_size)
    for block, cell in building.cells.items():
        if cell == (row, col):
            cx, cy = block_centre(building, block, block_size)
            return block if (x - cx) ** 2 + (y - cy) ** 2 <= tolerance ** 2 else None
    return None
