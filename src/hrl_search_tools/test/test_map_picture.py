"""Tests of the top-down map picture."""

from pathlib import Path

import cv2
from hrl_search_core.building import embedded_building_path, load_building
from hrl_search_tools.map_picture import draw_map, map_size
import pytest


@pytest.mark.parametrize('name', ['paper', 'large'])
def test_draw_map_writes_png_of_the_right_size(name: str, tmp_path: Path) -> None:
    building = load_building(embedded_building_path(name))
    true = {block: 2 if block in building.hazards else 1 for block in building.blocks}
    believed = dict.fromkeys(building.blocks, 0)
    believed[building.blocks[0]] = 1
    tracks = {robot.name: [robot.start, *building.neighbours(robot.start)[:1]]
              for robot in building.robots}
    found = {block: index == 0 for index, block in enumerate(building.survivors)}
    out = draw_map(building, true, believed, tracks, found, tmp_path / 'maps' / 'final.png')
    assert out == tmp_path / 'maps' / 'final.png'
    assert out.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    image = cv2.imread(str(out))
    assert image is not None
    width, height = map_size(building)
    assert image.shape == (height, width, 3)


def test_draw_map_rejects_bad_input(tmp_path: Path) -> None:
    building = load_building()
    with pytest.raises(ValueError, match='expected 0, 1 or 2'):
        draw_map(building, {(1, 1): 7}, {}, {}, {}, tmp_path / 'x.png')
    with pytest.raises(ValueError, match='not a block'):
        draw_map(building, {}, {}, {'member_1': [(5, 5)]}, {}, tmp_path / 'x.png')
