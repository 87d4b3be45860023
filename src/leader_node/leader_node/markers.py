"""
The leader's picture of the mission as RViz markers (``visualization_msgs/MarkerArray``).

Frame ``map`` (see :mod:`hrl_search_core.map_frame`): each block a flat cube coloured by its
believed status (grey unknown, green friendly, red hazardous), each robot a sphere above the
centre of its last reported block (blue working, orange standby, grey unknown) with a text
naming its assignment, and each survivor found a yellow star-like marker (a tall thin
cylinder with a sphere on top) above its block. One namespace per kind, so RViz can show
each on its own; the ids are stable from one publication to the next.
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from hrl_search_core.map_frame import block_centre, BLOCK_SIZE_M, MAP_FRAME
from hrl_search_core.team import Team
from hrl_search_core.vocabulary import BlockStatus, RobotMode
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

BLOCK_COLOUR = {BlockStatus.UNKNOWN: (0.6, 0.6, 0.6, 0.5),
                BlockStatus.FRIENDLY: (0.2, 0.75, 0.3, 0.6),
                BlockStatus.HAZARDOUS: (0.9, 0.15, 0.1, 0.8)}
ROBOT_COLOUR = {RobotMode.UNKNOWN: (0.5, 0.5, 0.5, 1.0),
                RobotMode.WORKING: (0.15, 0.35, 0.9, 1.0),
                RobotMode.STANDBY: (1.0, 0.55, 0.0, 1.0)}
SURVIVOR_COLOUR = (1.0, 0.9, 0.0, 1.0)
BLOCKS, ROBOTS, ORDERS, SURVIVORS = 'blocks', 'robots', 'assignments', 'survivors'
"""Marker namespaces."""


def _marker(header: Header, namespace: str, index: int, kind: int, x: float, y: float,
            z: float, scale: tuple[float, float, float],
            colour: tuple[float, float, float, float], text: str = '') -> Marker:
    return Marker(header=header, ns=namespace, id=index, type=kind, action=Marker.ADD,
                  pose=Pose(position=Point(x=x, y=y, z=z), orientation=Quaternion(w=1.0)),
                  scale=Vector3(x=scale[0], y=scale[1], z=scale[2]),
                  color=ColorRGBA(r=colour[0], g=colour[1], b=colour[2], a=colour[3]),
                  text=text)


def team_markers(team: Team, stamp: Time, block_size: float = BLOCK_SIZE_M) -> MarkerArray:
    """
    Return the markers of the leader's picture: blocks, robots, assignments, survivors.

    :param team: the leader's bookkeeping (believed block status, robots, survivors seen).
    :param stamp: the markers' stamp.
    :param block_size: side of one block in ``map`` [m], as the sim's ``block_size``.
    """
    header = Header(stamp=stamp, frame_id=MAP_FRAME)
    building = team.building
    markers = []
    for index, block in enumerate(building.blocks):
        x, y = block_centre(building, block, block_size)
        markers.append(_marker(header, BLOCKS, index, Marker.CUBE, x, y, 0.05,
                               (0.95 * block_size, 0.95 * block_size, 0.1),
                               BLOCK_COLOUR[team.block_status[block]],
                               f'{block[0]}.{block[1]}'))
    for index, robot in enumerate(team.robots.values()):
        block = robot.block or building.robot(robot.name).start
        x, y = block_centre(building, block, block_size)
        # Robots sharing a block stand side by side.
        x += (index - (len(team.robots) - 1) / 2) * 0.2 * block_size
        markers.append(_marker(header, ROBOTS, index, Marker.SPHERE, x, y, 0.5,
                               (0.6, 0.6, 0.6), ROBOT_COLOUR[robot.mode]))
        order = ('standby' if robot.mode is RobotMode.STANDBY
                 else f'partition {robot.partition}' if robot.partition else 'no order')
        markers.append(_marker(header, ORDERS, index, Marker.TEXT_VIEW_FACING, x, y, 1.4,
                               (0.0, 0.0, 0.5), (1.0, 1.0, 1.0, 1.0),
                               f'{robot.name}: {order}'))
    for index, block in enumerate(team.survivors_seen):
        x, y = block_centre(building, block, block_size)
        markers.append(_marker(header, SURVIVORS, index, Marker.CYLINDER, x, y, 1.0,
                               (0.15, 0.15, 2.0), SURVIVOR_COLOUR, f'survivor {block[0]}.'
                               f'{block[1]}'))
        markers.append(_marker(header, SURVIVORS, len(team.survivors_seen) + index,
                               Marker.SPHERE, x, y, 2.2, (0.7, 0.7, 0.7), SURVIVOR_COLOUR))
    return MarkerArray(markers=markers)
