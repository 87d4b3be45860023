"""The leader's RViz markers: blocks by believed status, robots, assignments, survivors."""

from builtin_interfaces.msg import Time
from hrl_search_core.building import load_building
from hrl_search_core.map_frame import block_centre
from hrl_search_core.team import Team
from hrl_search_core.vocabulary import BlockStatus, Health, RobotMode
from leader_node.markers import (
    BLOCK_COLOUR, BLOCKS, ORDERS, ROBOT_COLOUR, ROBOTS, SURVIVORS, team_markers)
import pytest
from visualization_msgs.msg import Marker

BUILDING = load_building()


def rgb(marker: Marker) -> tuple[float, float, float]:
    return (marker.color.r, marker.color.g, marker.color.b)


def test_markers_show_the_leaders_picture_in_the_map_frame():
    team = Team(BUILDING)
    burning, found = BUILDING.blocks[0], BUILDING.blocks[-1]
    team.block_report(burning, BlockStatus.HAZARDOUS, 1.0, False)
    team.block_report(found, BlockStatus.FRIENDLY, 1.0, True)
    robot = BUILDING.robot_names[0]
    team.heartbeat(robot, 1.0, Health.OK, 0.9, found)
    markers = team_markers(team, Time(sec=3), block_size=5.0).markers
    assert {m.header.frame_id for m in markers} == {'map'}
    assert len({(m.ns, m.id) for m in markers}) == len(markers)  # ids are unique
    blocks = {m.text: m for m in markers if m.ns == BLOCKS}
    assert len(blocks) == len(BUILDING.blocks)
    cube = blocks[f'{burning[0]}.{burning[1]}']
    assert cube.type == Marker.CUBE
    assert (cube.pose.position.x, cube.pose.position.y) == block_centre(BUILDING, burning)
    assert rgb(cube) == pytest.approx(BLOCK_COLOUR[BlockStatus.HAZARDOUS][:3], abs=1e-6)
    assert rgb(blocks[f'{found[0]}.{found[1]}']) == pytest.approx(
        BLOCK_COLOUR[BlockStatus.FRIENDLY][:3], abs=1e-6)
    robots = [m for m in markers if m.ns == ROBOTS]
    assert len(robots) == len(BUILDING.robots) and robots[0].type == Marker.SPHERE
    assert robots[0].pose.position.y == pytest.approx(block_centre(BUILDING, found)[1])
    assert rgb(robots[0]) == pytest.approx(ROBOT_COLOUR[RobotMode.WORKING][:3], abs=1e-6)
    orders = [m.text for m in markers if m.ns == ORDERS]
    assert orders[0].startswith(f'{robot}: partition ')
    survivors = [m for m in markers if m.ns == SURVIVORS]
    assert survivors and all(m.pose.position.x == pytest.approx(block_centre(BUILDING, found)[0])
                             for m in survivors)
