"""Tests of the map frame: block centres, and the block a position stands in."""

from hrl_search_core.building import load_building
from hrl_search_core.map_frame import block_at, block_centre


def test_every_centre_is_its_own_block_and_between_centres_is_none() -> None:
    building = load_building()
    for block in building.blocks:
        x, y = block_centre(building, block)
        assert block_at(building, x, y, 1.0) == block
        assert block_at(building, x + 0.9, y - 0.3, 1.0) == block, 'within the tolerance'
        assert block_at(building, x + 2.5, y, 1.0) is None, 'half-way to the next centre'
    assert block_at(building, -50.0, 0.0, 1.0) is None, 'outside the building'
    assert block_centre(building, (1, 3)) == (0.0, -5.0), 'row 1, col 0: 5 m toward -y'
