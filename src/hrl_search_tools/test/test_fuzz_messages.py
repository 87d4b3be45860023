"""Every fuzz message is refused by its receiver's checks, in buildings of every shape."""

from pathlib import Path
import random

from hrl_search_core.building import Building, embedded_building_path, load_building
from hrl_search_ros.block_reports import parse_block_status
from hrl_search_ros.validation import MalformedMessage
from hrl_search_sim.conversions import parse_move
from hrl_search_tools.fuzz import (
    bad_assignment, bad_battery, bad_block_status, bad_heartbeat, bad_image, bad_move,
    bad_team_state, Shape)
from leader_node.conversions import parse_heartbeat
from member_node.conversions import (
    image_to_rgb, parse_assignment, parse_battery, parse_team_state)
import pytest

NOW_S = 100.0
"""The receivers' clock [s, sim time]; fuzz stamps are 0, 1 or far ahead."""
DRAWS = 400


def _buildings() -> list[Building]:
    here = Path(__file__).resolve().parents[2] / 'hrl_search_core' / 'test' / 'buildings'
    return [load_building(embedded_building_path('paper')),
            load_building(embedded_building_path('large')),
            *(load_building(here / f'{name}.yaml') for name in ('tee', 'ell', 'ring', 'comb'))]


BUILDINGS = _buildings()


def _refused(check: object) -> bool:
    try:
        check()  # type: ignore[operator]
    except MalformedMessage:
        return True
    return False


@pytest.mark.parametrize('building', BUILDINGS, ids=lambda b: b.name)
def test_every_fuzz_message_is_refused(building: Building) -> None:
    rng = random.Random(3)
    shape = Shape.of(building)
    for robot in building.robot_names:
        for _ in range(DRAWS):
            beat = bad_heartbeat(rng, robot, shape)
            assert _refused(lambda: parse_heartbeat(beat, building, robot, NOW_S, 2.0)), beat
            report = bad_block_status(rng, robot, shape)
            assert _refused(lambda: parse_block_status(report, building, robot, NOW_S)), report
            order = bad_assignment(rng, robot, shape)
            assert _refused(lambda: parse_assignment(order, robot, building, NOW_S)), order
            state = bad_team_state(rng, shape)
            assert _refused(lambda: parse_team_state(state, building, robot, NOW_S)), state
            battery = bad_battery(rng)
            assert _refused(lambda: parse_battery(battery, NOW_S)), battery
            move = bad_move(rng, robot)
            assert _refused(lambda: parse_move(move, robot, NOW_S)), move
        for _ in range(DRAWS // 10):
            image = bad_image(rng)
            assert _refused(lambda: image_to_rgb(image)), image


def test_the_paper_shape_made_valid_messages_elsewhere() -> None:
    # What the fuzz sent before it knew the building: partition 3 is a block of the ring.
    ring = next(b for b in BUILDINGS if b.name == 'ring')
    rng = random.Random(3)
    made = [bad_block_status(rng, 'scout_a') for _ in range(DRAWS)]
    assert any(not _refused(lambda: parse_block_status(m, ring, 'scout_a', NOW_S))
               for m in made)
