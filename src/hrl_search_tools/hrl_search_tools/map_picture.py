"""
Top-down picture of a mission's final map, drawn with OpenCV (pure, no ROS, no PyBullet).

Each block is a square split down the middle: the left half is coloured by
the block's true status, the right half by the status the team believes
(unknown grey, friendly green, hazardous red). Walls between partitions and
around the building are thick dark lines with gaps at doors; robot tracks are
polylines through the blocks they visited, one colour per robot, labelled
with its name; survivors are stars, filled when found and hollow when not.
A legend sits to the right of the building.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import cv2
from hrl_search_core.building import BlockId, Building
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

CELL_PX = 120
MARGIN_PX = 40
TITLE_PX = 36
LEGEND_PX = 290
LEGEND_LINE_PX = 22
LEGEND_FIXED_LINES = 8

# BGR colours (OpenCV order).
STATUS_COLOURS: dict[int, tuple[int, int, int]] = {
    BlockStatus.UNKNOWN: (170, 170, 170),
    BlockStatus.FRIENDLY: (90, 180, 70),
    BlockStatus.HAZARDOUS: (60, 60, 210),
}
TRACK_COLOURS: tuple[tuple[int, int, int], ...] = (
    (200, 110, 20), (20, 140, 230), (150, 40, 160), (40, 160, 160),
    (30, 30, 30), (160, 90, 200), (0, 110, 60), (120, 60, 0))
WALL_COLOUR = (40, 40, 40)
BACKGROUND = (250, 250, 250)
FOUND_COLOUR = (0, 200, 255)
MISSED_COLOUR = (0, 0, 0)
FONT = cv2.FONT_HERSHEY_SIMPLEX


def map_size(building: Building) -> tuple[int, int]:
    """
    Return the (width, height) in pixels of the picture :func:`draw_map` draws.

    :param building: the building.
    :return: (width, height) [px].
    """
    rows = 1 + max(row for row, _ in building.cells.values())
    cols = 1 + max(col for _, col in building.cells.values())
    width = 2 * MARGIN_PX + cols * CELL_PX + LEGEND_PX
    lines = LEGEND_FIXED_LINES + len(building.robots)
    legend = TITLE_PX + 2 * MARGIN_PX + LEGEND_LINE_PX * lines
    height = max(TITLE_PX + 2 * MARGIN_PX + rows * CELL_PX, legend)
    return width, height


def draw_map(
    building: Building,
    true_status: Mapping[BlockId, int],
    believed_status: Mapping[BlockId, int],
    tracks: Mapping[str, Sequence[BlockId]],
    survivors_found: Mapping[BlockId, bool],
    path: str | Path,
) -> Path:
    """
    Draw the final map of a mission as a top-down PNG.

    :param building: the building searched.
    :param true_status: block -> 0 unknown, 1 friendly, 2 hazardous (the ground truth);
        missing blocks are drawn unknown.
    :param believed_status: block -> 0/1/2 as the team believes it; missing blocks unknown.
    :param tracks: robot name -> blocks it was in, in visit order.
    :param survivors_found: survivor block -> True when that survivor was found.
    :param path: file to write (parent folders are created); ``.png`` is the usual suffix.
    :return: the path written.
    :raises ValueError: if a status is not 0, 1 or 2, or a track names an unknown block.
    :raises OSError: if the file cannot be written.
    """
    for what, statuses in (('true_status', true_status), ('believed_status', believed_status)):
        for block, status in statuses.items():
            if status not in STATUS_COLOURS:
                raise ValueError(f'{what}[{block}] = {status!r}; expected 0, 1 or 2')
    for name, track in tracks.items():
        for block in track:
            if block not in building.cells:
                raise ValueError(f'track of {name} visits {block}, not a block of the building')
    width, height = map_size(building)
    image = np.full((height, width, 3), BACKGROUND, dtype=np.uint8)
    cv2.putText(image, f'{building.name}: left half true status, right half believed',
                (MARGIN_PX, 26), FONT, 0.55, (20, 20, 20), 1, cv2.LINE_AA)
    for block in building.blocks:
        _draw_block(image, building, block, int(true_status.get(block, 0)),
                    int(believed_status.get(block, 0)))
    _draw_walls(image, building)
    for block, found in survivors_found.items():
        if block in building.cells:
            _draw_star(image, _centre(building, block, (0, CELL_PX // 4)), 13, bool(found))
    for index, (name, track) in enumerate(tracks.items()):
        _draw_track(image, building, index, name, list(track), len(tracks))
    _draw_legend(image, building, list(tracks))
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), image):
        raise OSError(f'could not write the map picture to {out}')
    return out


def _origin(building: Building, block: BlockId) -> tuple[int, int]:
    row, col = building.cells[block]
    return MARGIN_PX + col * CELL_PX, TITLE_PX + MARGIN_PX + row * CELL_PX


def _centre(building: Building, block: BlockId,
            offset: tuple[int, int] = (0, 0)) -> tuple[int, int]:
    x, y = _origin(building, block)
    return x + CELL_PX // 2 + offset[0], y + CELL_PX // 2 + offset[1]


def _draw_block(image: NDArray[np.uint8], building: Building, block: BlockId,
                true: int, believed: int) -> None:
    x, y = _origin(building, block)
    half = CELL_PX // 2
    cv2.rectangle(image, (x, y), (x + half, y + CELL_PX), STATUS_COLOURS[true], -1)
    cv2.rectangle(image, (x + half, y), (x + CELL_PX, y + CELL_PX), STATUS_COLOURS[believed], -1)
    cv2.line(image, (x + half, y), (x + half, y + CELL_PX), (255, 255, 255), 1)
    cv2.rectangle(image, (x, y), (x + CELL_PX, y + CELL_PX), (120, 120, 120), 1)
    cv2.putText(image, f'{block[0]}.{block[1]}', (x + 5, y + 18), FONT, 0.5, (255, 255, 255),
                2, cv2.LINE_AA)
    cv2.putText(image, f'{block[0]}.{block[1]}', (x + 5, y + 18), FONT, 0.5, (20, 20, 20),
                1, cv2.LINE_AA)
    if true != believed:
        cv2.putText(image, '!', (x + CELL_PX - 14, y + 20), FONT, 0.6, (0, 0, 0), 2, cv2.LINE_AA)


def _draw_walls(image: NDArray[np.uint8], building: Building) -> None:
    """Draw thick lines where partitions meet or the building ends, with gaps at doors."""
    owner = {cell: block for block, cell in building.cells.items()}
    door_gap = CELL_PX // 3
    for block, (row, col) in building.cells.items():
        x, y = _origin(building, block)
        sides = {
            (row, col + 1): ((x + CELL_PX, y), (x + CELL_PX, y + CELL_PX)),
            (row, col - 1): ((x, y), (x, y + CELL_PX)),
            (row + 1, col): ((x, y + CELL_PX), (x + CELL_PX, y + CELL_PX)),
            (row - 1, col): ((x, y), (x + CELL_PX, y)),
        }
        for cell, (a, b) in sides.items():
            other = owner.get(cell)
            if other is not None and other[0] == block[0]:
                continue
            if other is not None and building.connected(block, other):
                mid = ((a[0] + b[0]) // 2, (a[1] + b[1]) // 2)
                dx, dy = (0, door_gap // 2) if a[0] == b[0] else (door_gap // 2, 0)
                cv2.line(image, a, (mid[0] - dx, mid[1] - dy), WALL_COLOUR, 5)
                cv2.line(image, (mid[0] + dx, mid[1] + dy), b, WALL_COLOUR, 5)
            else:
                cv2.line(image, a, b, WALL_COLOUR, 5)


def _draw_star(image: NDArray[np.uint8], centre: tuple[int, int], radius: int,
               found: bool) -> None:
    angles = np.pi / 2 + np.arange(10) * np.pi / 5
    radii = np.where(np.arange(10) % 2 == 0, radius, radius * 0.45)
    points = np.stack([centre[0] + radii * np.cos(angles),
                       centre[1] - radii * np.sin(angles)], axis=1).round().astype(np.int32)
    if found:
        cv2.fillPoly(image, [points], FOUND_COLOUR, cv2.LINE_AA)
    cv2.polylines(image, [points], True, MISSED_COLOUR, 2 if not found else 1, cv2.LINE_AA)


def _draw_track(image: NDArray[np.uint8], building: Building, index: int, name: str,
                track: list[BlockId], n_tracks: int) -> None:
    if not track:
        return
    colour = TRACK_COLOURS[index % len(TRACK_COLOURS)]
    # Offset each robot's line a little so tracks through the same blocks stay apart.
    spread = CELL_PX // 2 // max(n_tracks, 1)
    shift = int((index - (n_tracks - 1) / 2) * spread)
    points = np.array([_centre(building, block, (shift, shift - CELL_PX // 8))
                       for block in track], dtype=np.int32)
    cv2.polylines(image, [points], False, colour, 3, cv2.LINE_AA)
    cv2.circle(image, tuple(int(v) for v in points[0]), 6, colour, -1, cv2.LINE_AA)
    end = tuple(int(v) for v in points[-1])
    cv2.rectangle(image, (end[0] - 6, end[1] - 6), (end[0] + 6, end[1] + 6), colour, -1)
    cv2.putText(image, name, (end[0] + 8, end[1] - 8), FONT, 0.45, colour, 1, cv2.LINE_AA)


def _draw_legend(image: NDArray[np.uint8], building: Building, names: list[str]) -> None:
    cols = 1 + max(col for _, col in building.cells.values())
    x = 2 * MARGIN_PX + cols * CELL_PX + 10
    y = TITLE_PX + MARGIN_PX
    line = LEGEND_LINE_PX

    def text(label: str, at: tuple[int, int]) -> None:
        cv2.putText(image, label, at, FONT, 0.45, (20, 20, 20), 1, cv2.LINE_AA)

    text('block: left = true, right = believed', (x, y))
    y += line
    for status, colour in STATUS_COLOURS.items():
        cv2.rectangle(image, (x, y - 12), (x + 18, y + 4), colour, -1)
        text(BlockStatus(status).name.lower(), (x + 26, y))
        y += line
    _draw_star(image, (x + 9, y - 5), 9, True)
    text('survivor found', (x + 26, y))
    y += line
    _draw_star(image, (x + 9, y - 5), 9, False)
    text('survivor not found', (x + 26, y))
    y += line
    cv2.line(image, (x, y - 4), (x + 18, y - 4), WALL_COLOUR, 5)
    text('wall (gap = door)', (x + 26, y))
    y += line
    text('tracks: dot = start, square = end', (x, y))
    y += line
    for index, name in enumerate(names):
        colour = TRACK_COLOURS[index % len(TRACK_COLOURS)]
        cv2.line(image, (x, y - 4), (x + 18, y - 4), colour, 3)
        text(name, (x + 26, y))
        y += line
