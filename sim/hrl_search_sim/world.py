"""
The burning building as a PyBullet world: pure Python, no ROS.

One :class:`BurningBuildingWorld` owns one PyBullet client in ``p.DIRECT``
mode and renders with ``ER_TINY_RENDERER`` (no screen, no GPU). Every block
of the building is a floor tile; walls stand between partitions (open where
the building has a door) and around the outside. Burning blocks hold flames
(nested red, orange and yellow tongues, brightest at the core), a glowing
floor patch and smoke. Survivors lie in their blocks wearing a high-visibility
lime vest with two silver reflective bands. Friendly blocks hold distractors a
naive colour rule would take for fire: orange boxes, red drums, yellow crates,
smoke without flame, and dim or bright light.

Robots do not drive: a move is a jump of one block, following
:meth:`hrl_search_core.building.Building.move`, so the world needs no physics
stepping; :meth:`BurningBuildingWorld.step` advances time (fire spread and
destruction) and the sim node decides how many steps a second of sim time is.

The dynamics and the block truth are not this module's: they are
:class:`hrl_search_core.world_model.WorldModel`'s, which this world steps and
renders (flames where it burns, wrecks where it destroyed a robot, bodies
where its robots are), so the headless missions run the very same world.

Over 400 lines: the scene (walls, doors, flames, smoke, survivors, distractors,
robots, cameras) is one concern, and its geometry reads best in one place.

Layout of a block (seen from above, +y is Straight, one block is
``block_size`` metres square)::

    +-------------------------+
    |  [d]      fire      [d] |   far row: fire slot in the middle, distractor slots
    |                         |
    | [d]     survivor    [d] |   near row: survivor lying across, distractor slots
    |          robot(s)       |   robots stand near the back edge, camera looks ahead
    +-------------------------+

Each robot carries a mast camera ``camera_height`` metres up, pitched down
toward the block centre with a field of view that covers its own block's
content and none of its neighbours', so a frame shows the block the robot is
in: that block's status and survivor are the frame's ground truth.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
import enum
import math

from hrl_search_core.building import BlockId, Building
from hrl_search_core.map_frame import block_centre, BLOCK_SIZE_M
from hrl_search_core.vocabulary import Move
from hrl_search_core.world_model import (
    dynamics_rngs, DynamicsParams, RobotState, SensorFault, StepResult, world_seeds, WorldModel)
import numpy as np
from numpy.typing import NDArray
import pybullet as p
from pybullet_utils import bullet_client

Colour = tuple[float, float, float]

CONCRETE: Colour = (0.58, 0.58, 0.56)
WALL: Colour = (0.74, 0.71, 0.64)
ROBOT_BODY: Colour = (0.16, 0.22, 0.34)
ROBOT_MAST: Colour = (0.25, 0.25, 0.28)
WRECK: Colour = (0.08, 0.08, 0.08)
FLAME_RED: Colour = (0.86, 0.10, 0.03)
FLAME_ORANGE: Colour = (1.00, 0.48, 0.04)
FLAME_CORE: Colour = (1.00, 0.90, 0.45)
GLOW: tuple[Colour, ...] = ((0.40, 0.11, 0.03), (0.70, 0.22, 0.05), (0.92, 0.45, 0.08))
SMOKE: tuple[Colour, ...] = ((0.30, 0.30, 0.31), (0.40, 0.40, 0.41), (0.50, 0.49, 0.49))
VEST: Colour = (0.35, 1.00, 0.10)
REFLECTIVE: Colour = (0.88, 0.88, 0.90)
SKIN: Colour = (0.86, 0.66, 0.52)
TROUSERS: Colour = (0.10, 0.14, 0.38)
ORANGE_BOX: Colour = (1.00, 0.45, 0.00)
RED_DRUM: Colour = (0.80, 0.06, 0.05)
YELLOW_CRATE: Colour = (1.00, 0.82, 0.10)

WALL_HEIGHT = 1.2
WALL_THICKNESS = 0.12
DOOR_WIDTH = 1.6
LIGHT_DIRECTION = (0.4, -0.6, 1.0)


class Distractor(enum.Enum):
    """Objects in friendly blocks that a naive colour rule would take for fire."""

    ORANGE_BOX = 'orange_box'  # matte orange storage box
    RED_DRUM = 'red_drum'  # red upright drum (an extinguisher cabinet, a barrel)
    YELLOW_CRATE = 'yellow_crate'  # flame-core coloured crate
    SMOKE = 'smoke'  # smoke drifted in from a fire elsewhere, with no flame


class RobotDestroyedError(RuntimeError):
    """Raised when a destroyed robot is asked for a camera frame."""


@dataclass(frozen=True)
class WorldParams:
    """Tunables of the world; validated on construction."""

    camera_width: int = 160
    """Camera image width [px]."""
    camera_height: int = 120
    """Camera image height [px]."""
    camera_fov_deg: float = 42.0
    """Vertical field of view of the robots' cameras [deg]."""
    destroy_probability: float = 0.02
    """Chance per step that a robot in a burning block is destroyed [0, 1]."""
    energy_per_move: float = 0.01
    """Battery spent by one Left/Right/Straight/Back move, blocked or not [fraction of full]."""
    energy_per_stay: float = 0.002
    """Battery spent by one Stay [fraction of full]."""
    distractor_density: float = 0.4
    """Chance that a friendly block holds each kind of distractor object [0, 1]."""
    light_range: tuple[float, float] = (0.35, 1.5)
    """Range of per-block light levels drawn uniformly; 1.0 is normal light [1]."""
    fire_light: float = 0.8
    """Lowest light level of a burning block: fire lights the room it burns in [1]."""
    fire_spread_per_step: float | None = None
    """Chance that fire spreads to a neighbour per step; None takes the building's [0, 1]."""
    block_size: float = BLOCK_SIZE_M
    """Side of a block's floor tile [m]."""
    seed: int = 0
    """Seed of the scene layout, the fire and destruction draws and the noise frames."""

    def __post_init__(self) -> None:
        """
        Check every field.

        :raises ValueError: naming the first field out of range.
        """
        if not (8 <= self.camera_width <= 4096 and 8 <= self.camera_height <= 4096):
            raise ValueError(f'camera_width and camera_height must be 8..4096 px, got '
                             f'{self.camera_width}x{self.camera_height}')
        if not 10.0 <= self.camera_fov_deg <= 120.0:
            raise ValueError(f'camera_fov_deg must be in [10, 120], got {self.camera_fov_deg}')
        for name in ('destroy_probability', 'energy_per_move', 'energy_per_stay',
                     'distractor_density'):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f'{name} must be in [0, 1], got {value}')
        if self.fire_spread_per_step is not None and not 0.0 <= self.fire_spread_per_step <= 1.0:
            raise ValueError(f'fire_spread_per_step must be in [0, 1] or None, '
                             f'got {self.fire_spread_per_step}')
        low, high = self.light_range
        if not 0.1 <= low <= high <= 3.0:
            raise ValueError(f'light_range must satisfy 0.1 <= low <= high <= 3, '
                             f'got {self.light_range}')
        if not 0.1 <= self.fire_light <= 3.0:
            raise ValueError(f'fire_light must be in [0.1, 3], got {self.fire_light}')
        if not 3.0 <= self.block_size <= 20.0:
            raise ValueError(f'block_size must be in [3, 20] m, got {self.block_size}')
        if self.seed < 0:
            raise ValueError(f'seed must be >= 0, got {self.seed}')


@dataclass(frozen=True)
class BlockTruth:
    """The true state of one block."""

    burning: bool
    """True when the block is on fire (HAZARDOUS); smoke alone does not count."""
    survivor: bool
    """True when a survivor lies in the block."""
    smoke: bool
    """True when the block holds smoke (every burning block, and SMOKE distractors)."""
    distractors: tuple[str, ...]
    """Values of the :class:`Distractor` objects in the block, sorted."""
    light: float
    """Light level the block is rendered with (burning blocks at least ``fire_light``) [1]."""


@dataclass(frozen=True)
class GroundTruth:
    """The whole world's truth at one step: for evaluation only, never for the agents."""

    step: int
    """Steps taken since the world was built."""
    blocks: dict[BlockId, BlockTruth]
    """Every block's truth."""
    robots: dict[str, RobotState]
    """Every robot's state."""


@dataclass
class _Part:
    """One visual primitive of a compound body, placed relative to the body's origin."""

    shape: int
    colour: Colour
    position: tuple[float, float, float]
    half_extents: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    length: float = 0.0
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


@dataclass
class _Robot:
    index: int
    body: int


@dataclass
class _Block:
    centre: tuple[float, float]
    light: float
    fire_x: float
    survivor: bool = False
    distractors: set[Distractor] = field(default_factory=set)
    fire_body: int | None = None
    smoke_body: int | None = None
    distractor_bodies: list[int] = field(default_factory=list)


class BurningBuildingWorld:
    """
    A building on fire, its survivors and its robots, rendered by PyBullet.

    The world is deterministic for ``params.seed``: the scene layout, the
    fire-spread and destruction draws, and the noise frames of faulty sensors
    each come from their own stream of one ``np.random.SeedSequence``, so
    rendering or injecting a sensor fault never changes where fire goes.
    """

    def __init__(self, building: Building, params: WorldParams | None = None) -> None:
        """
        Build the scene in a new ``p.DIRECT`` client.

        :param building: the checked building (see ``hrl_search_core.building``).
        :param params: world tunables; defaults to ``WorldParams()``.
        """
        self._building = building
        self._params = params if params is not None else WorldParams()
        layout_seq, dynamics_seq, noise_seq = world_seeds(self._params.seed)
        self._layout_rng = np.random.default_rng(layout_seq)
        self._rngs = dynamics_rngs(dynamics_seq)
        self._noise_rng = np.random.default_rng(noise_seq)
        self._model = WorldModel(building, DynamicsParams(
            destroy_probability=self._params.destroy_probability,
            energy_per_move=self._params.energy_per_move,
            energy_per_stay=self._params.energy_per_stay,
            fire_spread_per_step=self._params.fire_spread_per_step), hazards=())
        self._client: bullet_client.BulletClient | None = bullet_client.BulletClient(
            connection_mode=p.DIRECT)
        self._projection = self._client.computeProjectionMatrixFOV(
            fov=self._params.camera_fov_deg,
            aspect=self._params.camera_width / self._params.camera_height,
            nearVal=0.1, farVal=3.0 * self._params.block_size)
        self._blocks: dict[BlockId, _Block] = {}
        self._build_structure()
        for block in building.blocks:
            self._layout_block(block)
        for block in building.hazards:
            self.ignite(block)
        for block in building.survivors:
            self._add_survivor(block)
        self._robots: dict[str, _Robot] = {}
        for index, robot in enumerate(building.robots):
            self._robots[robot.name] = _Robot(index, self._add_robot_body(index))
            self._place_robot(robot.name)

    # -- lifetime --------------------------------------------------------------------------

    def close(self) -> None:
        """Disconnect the PyBullet client; the world cannot be used afterwards."""
        if self._client is not None:
            self._client.disconnect()
            self._client = None

    def __enter__(self) -> BurningBuildingWorld:
        """Use the world as a context manager that closes it on exit."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the world."""
        self.close()

    @property
    def _pb(self) -> bullet_client.BulletClient:
        if self._client is None:
            raise RuntimeError('the world has been closed')
        return self._client

    @property
    def building(self) -> Building:
        """Return the building this world was built from."""
        return self._building

    @property
    def params(self) -> WorldParams:
        """Return the world's parameters."""
        return self._params

    @property
    def model(self) -> WorldModel:
        """Return the dynamics this world renders (read it; change it through the world)."""
        return self._model

    @property
    def body_count(self) -> int:
        """Return the number of PyBullet bodies (a few dozen, so rendering stays cheap)."""
        return self._pb.getNumBodies()

    # -- robots ----------------------------------------------------------------------------

    def render(self, robot_name: str) -> NDArray[np.uint8]:
        """
        Render the camera of one robot, looking into the block it stands in.

        :param robot_name: a robot of the building.
        :return: RGB image, shape (camera_height, camera_width, 3), dtype uint8.
            A camera with a sensor fault returns noise or black frames.
        :raises KeyError: if there is no such robot.
        :raises RobotDestroyedError: if the robot has been destroyed.
        """
        state = self._model.robot_state(robot_name)
        if not state.alive:
            raise RobotDestroyedError(f'robot {robot_name!r} is destroyed and renders nothing')
        shape = (self._params.camera_height, self._params.camera_width, 3)
        if state.sensor_fault is SensorFault.BLACK:
            return np.zeros(shape, dtype=np.uint8)
        if state.sensor_fault is SensorFault.NOISE:
            return self._noise_rng.integers(0, 256, size=shape, dtype=np.uint8)
        eye, target = self._camera_pose(state.position)
        view = self._pb.computeViewMatrix(eye, target, (0.0, 0.0, 1.0))
        light = self._blocks[state.position].light
        _, _, rgba, _, _ = self._pb.getCameraImage(
            self._params.camera_width, self._params.camera_height, view, self._projection,
            renderer=p.ER_TINY_RENDERER, shadow=0, lightDirection=LIGHT_DIRECTION,
            lightAmbientCoeff=0.75 * light, lightDiffuseCoeff=0.35 * light,
            lightSpecularCoeff=0.0, flags=p.ER_NO_SEGMENTATION_MASK)
        return np.asarray(rgba, dtype=np.uint8).reshape(shape[0], shape[1], 4)[:, :, :3].copy()

    def move(self, robot_name: str, action: Move | int) -> BlockId:
        """
        Execute one move command of a robot in the model and show it.

        :param robot_name: a robot of the building.
        :param action: one of :class:`hrl_search_core.building.Move` (1-5).
        :return: the robot's block after the move.
        :raises KeyError: if there is no such robot.
        :raises ValueError: if ``action`` is not 1-5.
        """
        before = self._model.robot_state(robot_name).position
        after = self._model.move(robot_name, action)
        if after != before:
            self._place_robot(robot_name)
        return after

    def place(self, robot_name: str, block: BlockId) -> None:
        """
        Put a robot straight into a block, for scenario set-up and tests; costs no energy.

        :raises KeyError: if there is no such robot or block.
        """
        self._model.place(robot_name, block)
        self._place_robot(robot_name)

    def robot_state(self, robot_name: str) -> RobotState:
        """
        Return a snapshot of one robot's state.

        :raises KeyError: if there is no such robot.
        """
        return self._model.robot_state(robot_name)

    # -- time ------------------------------------------------------------------------------

    def step(self) -> StepResult:
        """
        Advance the model by one world step and render what changed.

        :return: the blocks ignited and robots destroyed in this step.
        """
        result = self._model.step(self._rngs)
        for block in result.ignited:
            self._show_fire(block)
        for name in result.destroyed:
            self._show_wreck(name)
        return result

    def ground_truth(self) -> GroundTruth:
        """Return the truth of every block and robot, for evaluation only."""
        burning = self._model.burning
        blocks = {
            block: BlockTruth(
                burning=block in burning, survivor=state.survivor,
                smoke=block in burning or Distractor.SMOKE in state.distractors,
                distractors=tuple(sorted(d.value for d in state.distractors)),
                light=state.light)
            for block, state in self._blocks.items()}
        robots = {name: self._model.robot_state(name) for name in self._robots}
        return GroundTruth(self._model.steps, blocks, robots)

    # -- scene edits and fault injection ---------------------------------------------------

    def ignite(self, block: BlockId) -> None:
        """
        Set a block on fire and add its flames, glow and smoke (no-op if it burns already).

        A SMOKE distractor in the block gives way to the fire's own smoke; the
        block's light rises to at least ``fire_light``.

        :raises KeyError: if the block is not in the building.
        """
        if self._model.ignite(block):
            self._show_fire(block)

    def add_survivor(self, block: BlockId) -> None:
        """
        Lay a survivor in a block (no-op if one lies there), for scenarios and measurements.

        :raises KeyError: if the block is not in the building.
        """
        if not self._blocks[block].survivor:
            self._model.survivors = self._model.survivors | {block}
            self._add_survivor(block)

    def add_distractor(self, block: BlockId, kind: Distractor) -> None:
        """
        Put a distractor in a block (no-op if that kind is there already).

        Smoke is not added to a burning block, which has its own.

        :raises KeyError: if the block is not in the building.
        """
        state = self._blocks[block]
        if kind in state.distractors or (kind is Distractor.SMOKE
                                         and block in self._model.burning):
            return
        state.distractors.add(kind)
        cx, cy = state.centre
        s = self._params.block_size
        if kind is Distractor.SMOKE:
            state.smoke_body = self._compound(
                (cx + state.fire_x, cy + 0.18 * s, 0.0), self._smoke_parts(0.0))
            return
        taken = len(state.distractor_bodies)
        # Four slots in the block's corners, visible to the camera and clear of
        # the fire slot and the survivor; the kinds fill them in a fixed order.
        slots = ((-0.30, 0.26), (0.30, 0.26), (-0.34, -0.22), (0.34, -0.22))
        sx, sy = slots[taken % len(slots)]
        yaw = float(self._layout_rng.uniform(-0.5, 0.5))
        orientation = tuple(self._pb.getQuaternionFromEuler((0.0, 0.0, yaw)))
        size = float(self._layout_rng.uniform(0.85, 1.15))
        if kind is Distractor.ORANGE_BOX:
            half = (0.32 * size, 0.24 * size, 0.22 * size)
            parts = [_Part(p.GEOM_BOX, ORANGE_BOX, (0.0, 0.0, half[2]), half_extents=half,
                           orientation=orientation)]
        elif kind is Distractor.YELLOW_CRATE:
            half = (0.26 * size, 0.26 * size, 0.18 * size)
            parts = [_Part(p.GEOM_BOX, YELLOW_CRATE, (0.0, 0.0, half[2]), half_extents=half,
                           orientation=orientation)]
        else:
            parts = [_Part(p.GEOM_CYLINDER, RED_DRUM, (0.0, 0.0, 0.35 * size),
                           radius=0.22 * size, length=0.7 * size)]
        state.distractor_bodies.append(
            self._compound((cx + sx * s, cy + sy * s, 0.0), parts))

    def set_light(self, block: BlockId, level: float) -> None:
        """
        Set a block's light level (1.0 normal; burning blocks stay at least ``fire_light``).

        :raises KeyError: if the block is not in the building.
        :raises ValueError: if the level is outside [0.1, 3].
        """
        if not 0.1 <= level <= 3.0:
            raise ValueError(f'light level must be in [0.1, 3], got {level}')
        state = self._blocks[block]
        state.light = (max(level, self._params.fire_light) if block in self._model.burning
                       else level)

    def destroy(self, robot_name: str) -> None:
        """
        Destroy a robot: it stops moving and rendering; its wreck stays, blackened.

        :raises KeyError: if there is no such robot.
        """
        if self._model.destroy(robot_name):
            self._show_wreck(robot_name)

    def freeze(self, robot_name: str, frozen: bool = True) -> None:
        """
        Hang a robot (it ignores moves and sends no frames) or, with ``frozen=False``, thaw it.

        :raises KeyError: if there is no such robot.
        """
        self._model.freeze(robot_name, frozen)

    def drain_battery(self, robot_name: str, energy: float = 0.0) -> None:
        """
        Set a robot's battery to ``energy`` (default empty); an empty robot cannot move.

        :raises KeyError: if there is no such robot.
        :raises ValueError: if ``energy`` is outside [0, 1].
        """
        self._model.drain_battery(robot_name, energy)

    def sensor_fault(self, robot_name: str, kind: SensorFault = SensorFault.NOISE) -> None:
        """
        Break (or, with ``SensorFault.NONE``, repair) a robot's camera.

        :raises KeyError: if there is no such robot.
        """
        self._model.sensor_fault(robot_name, kind)

    def clear_faults(self, robot_name: str) -> None:
        """
        Undo freeze and sensor faults (a destroyed robot stays destroyed).

        :raises KeyError: if there is no such robot.
        """
        self._model.clear_faults(robot_name)

    def _show_fire(self, block: BlockId) -> None:
        """Render a block the model has set burning: flames, light, smoke replaces smoke."""
        state = self._blocks[block]
        state.light = max(state.light, self._params.fire_light)
        if state.smoke_body is not None:
            self._pb.removeBody(state.smoke_body)
            state.smoke_body = None
            state.distractors.discard(Distractor.SMOKE)
        state.fire_body = self._add_fire(block)

    def _show_wreck(self, robot_name: str) -> None:
        body = self._robots[robot_name].body
        for link in range(-1, self._pb.getNumJoints(body)):
            self._pb.changeVisualShape(body, link, rgbaColor=(*WRECK, 1.0))

    # -- scene construction ----------------------------------------------------------------

    def _centre(self, block: BlockId) -> tuple[float, float]:
        return block_centre(self._building, block, self._params.block_size)

    def _compound(self, origin: Sequence[float], parts: Sequence[_Part]) -> int:
        """Create one static body from visual parts: the first is its base, the rest links."""
        pb = self._pb
        shapes = []
        for part in parts:
            rgba = (*part.colour, 1.0)
            if part.shape == p.GEOM_BOX:
                shape = pb.createVisualShape(p.GEOM_BOX, halfExtents=part.half_extents,
                                             rgbaColor=rgba)
            elif part.shape == p.GEOM_SPHERE:
                shape = pb.createVisualShape(p.GEOM_SPHERE, radius=part.radius, rgbaColor=rgba)
            else:
                shape = pb.createVisualShape(part.shape, radius=part.radius, length=part.length,
                                             rgbaColor=rgba)
            shapes.append(shape)
        base, links = parts[0], parts[1:]
        n = len(links)
        return pb.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=shapes[0],
            basePosition=[origin[i] + base.position[i] for i in range(3)],
            baseOrientation=base.orientation,
            linkMasses=[0.0] * n, linkCollisionShapeIndices=[-1] * n,
            linkVisualShapeIndices=shapes[1:],
            linkPositions=[[link.position[i] - base.position[i] for i in range(3)]
                           for link in links],
            linkOrientations=[link.orientation for link in links],
            linkInertialFramePositions=[[0.0, 0.0, 0.0]] * n,
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * n,
            linkParentIndices=[0] * n, linkJointTypes=[p.JOINT_FIXED] * n,
            linkJointAxis=[[0.0, 0.0, 1.0]] * n)

    def _build_structure(self) -> None:
        """Add the floors of every block and the walls, as one static body."""
        s = self._params.block_size
        parts: list[_Part] = []
        for block in self._building.blocks:
            cx, cy = self._centre(block)
            shade = float(self._layout_rng.uniform(-0.04, 0.04))
            colour = tuple(c + shade for c in CONCRETE)
            parts.append(_Part(p.GEOM_BOX, colour, (cx, cy, -0.02),  # type: ignore[arg-type]
                               half_extents=(s / 2, s / 2, 0.02)))
        owner = {cell: block for block, cell in self._building.cells.items()}
        for block, (row, col) in sorted(self._building.cells.items()):
            cx, cy = self._centre(block)
            # Each edge once: the east and south edges of every block, and the
            # west and north edges where there is no block beyond.
            edges = [((row, col + 1), (cx + s / 2, cy), True),
                     ((row + 1, col), (cx, cy - s / 2), False)]
            if (row, col - 1) not in owner:
                edges.append(((row, col - 1), (cx - s / 2, cy), True))
            if (row - 1, col) not in owner:
                edges.append(((row - 1, col), (cx, cy + s / 2), False))
            for cell, (ex, ey), vertical in edges:
                other = owner.get(cell)
                if other is not None and other[0] == block[0]:
                    continue
                door = other is not None and self._building.connected(block, other)
                parts.extend(self._wall(ex, ey, vertical, door))
        self._compound((0.0, 0.0, 0.0), parts)

    def _wall(self, x: float, y: float, vertical: bool, door: bool) -> list[_Part]:
        s = self._params.block_size
        h = WALL_HEIGHT / 2
        t = WALL_THICKNESS / 2
        if not door:
            half = (t, s / 2, h) if vertical else (s / 2, t, h)
            return [_Part(p.GEOM_BOX, WALL, (x, y, h), half_extents=half)]
        piece = (s - DOOR_WIDTH) / 4
        offset = DOOR_WIDTH / 2 + piece
        parts = []
        for sign in (-1.0, 1.0):
            if vertical:
                parts.append(_Part(p.GEOM_BOX, WALL, (x, y + sign * offset, h),
                                   half_extents=(t, piece, h)))
            else:
                parts.append(_Part(p.GEOM_BOX, WALL, (x + sign * offset, y, h),
                                   half_extents=(piece, t, h)))
        return parts

    def _layout_block(self, block: BlockId) -> None:
        """Draw the block's light level and, unless it starts burning, its distractors."""
        low, high = self._params.light_range
        light = float(self._layout_rng.uniform(low, high))
        fire_x = float(self._layout_rng.uniform(-0.1, 0.1)) * self._params.block_size
        self._blocks[block] = _Block(self._centre(block), light, fire_x)
        kinds = [kind for kind in Distractor
                 if self._layout_rng.random() < self._params.distractor_density]
        if block not in self._building.hazards:  # the fire's own smoke takes SMOKE's place
            for kind in kinds:
                self.add_distractor(block, kind)

    def _smoke_parts(self, behind: float) -> list[_Part]:
        rng = self._layout_rng
        parts = []
        for i in range(4):
            colour = SMOKE[int(rng.integers(len(SMOKE)))]
            parts.append(_Part(
                p.GEOM_SPHERE, colour,
                (float(rng.uniform(-0.6, 0.6)), behind + float(rng.uniform(0.0, 0.4)),
                 0.35 + 0.25 * i + float(rng.uniform(0.0, 0.15))),
                radius=float(rng.uniform(0.28, 0.42))))
        return parts

    def _add_fire(self, block: BlockId) -> int:
        """Add flames (nested tongues, core toward the camera), a floor glow and smoke."""
        state = self._blocks[block]
        cx, cy = state.centre
        s = self._params.block_size
        rng = self._layout_rng
        parts: list[_Part] = []
        for i, (radius, colour) in enumerate(zip((1.0, 0.75, 0.5), GLOW)):
            parts.append(_Part(p.GEOM_CYLINDER, colour, (0.0, 0.0, 0.002 + 0.002 * i),
                               radius=radius * s / 5, length=0.004))
        for _ in range(4):
            dx = float(rng.uniform(-0.5, 0.5))
            dy = float(rng.uniform(-0.25, 0.25))
            height = float(rng.uniform(0.5, 0.9))
            # The camera looks down from above the block's near edge, so each
            # inner layer stands a little taller and nearer: the picture shows a
            # bright yellow core inside orange inside red, like a fire from above.
            for layer, (colour, radius) in enumerate(
                    ((FLAME_RED, 0.26), (FLAME_ORANGE, 0.18), (FLAME_CORE, 0.09))):
                top = height + 0.14 * layer
                length = max(top - 2 * radius, 0.05)
                parts.append(_Part(p.GEOM_CAPSULE, colour,
                                   (dx, dy - 0.05 * layer, top - radius - length / 2),
                                   radius=radius, length=length))
        parts.extend(self._smoke_parts(0.6))
        return self._compound((cx + state.fire_x, cy + 0.18 * s, 0.0), parts)

    def _add_survivor(self, block: BlockId) -> None:
        """Lay a survivor across the block: trousers, a lime vest with silver bands, a head."""
        state = self._blocks[block]
        state.survivor = True
        cx, cy = state.centre
        s = self._params.block_size
        rng = self._layout_rng
        facing = 1.0 if rng.random() < 0.5 else -1.0
        across = p.getQuaternionFromEuler((0.0, math.pi / 2, 0.0))
        parts = [
            _Part(p.GEOM_BOX, VEST, (0.0, 0.0, 0.14), half_extents=(0.32, 0.24, 0.12)),
            _Part(p.GEOM_BOX, REFLECTIVE, (-0.12, 0.0, 0.265), half_extents=(0.04, 0.245, 0.005)),
            _Part(p.GEOM_BOX, REFLECTIVE, (0.12, 0.0, 0.265), half_extents=(0.04, 0.245, 0.005)),
            _Part(p.GEOM_SPHERE, SKIN, (facing * 0.48, 0.0, 0.13), radius=0.13),
            _Part(p.GEOM_CAPSULE, TROUSERS, (-facing * 0.68, 0.0, 0.11), radius=0.11,
                  length=0.52, orientation=across),
        ]
        x = cx + float(rng.uniform(-0.03, 0.03)) * s
        y = cy + float(rng.uniform(-0.14, -0.10)) * s
        self._compound((x, y, 0.0), parts)

    def _add_robot_body(self, index: int) -> int:
        parts = [
            _Part(p.GEOM_BOX, ROBOT_BODY, (0.0, 0.0, 0.15), half_extents=(0.25, 0.2, 0.12)),
            _Part(p.GEOM_CYLINDER, ROBOT_MAST, (0.0, -0.1, 0.6), radius=0.03, length=0.9),
        ]
        return self._compound((0.0, 0.0, 0.0), parts)

    def _place_robot(self, robot_name: str) -> None:
        """Stand a robot's body in its block: near the back edge, side by side."""
        index, body = self._robots[robot_name].index, self._robots[robot_name].body
        cx, cy = self._blocks[self._model.robot_state(robot_name).position].centre
        s = self._params.block_size
        n = len(self._building.robots)
        x, y = cx + (index - (n - 1) / 2) * 0.08 * s, cy - 0.44 * s
        self._pb.resetBasePositionAndOrientation(body, (x, y, 0.15), (0.0, 0.0, 0.0, 1.0))

    def _camera_pose(self, block: BlockId) -> tuple[tuple[float, float, float],
                                                    tuple[float, float, float]]:
        """
        Mast camera pose: above the block's near side, looking down at its centre.

        Every robot in a block sees it from the same pose (it is the block's
        observation point), so where a robot stands never changes what it sees.
        """
        cx, cy = self._blocks[block].centre
        s = self._params.block_size
        return (cx, cy - 0.2 * s, 0.96 * s), (cx, cy + 0.02 * s, 0.0)
