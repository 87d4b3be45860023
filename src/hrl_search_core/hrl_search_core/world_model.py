"""
The burning building's dynamics as a pure model: fire, destruction, energy, moves, faults.

No rendering and no clock: :class:`WorldModel` holds the block truth (burning, survivor)
and every robot's body state (block, battery, alive, frozen, sensor fault), and
:meth:`WorldModel.step` advances it by one world step with the ``np.random.Generator``
it is given, returning what changed (a FuncEnv-like ``step(rngs) -> events``). The PyBullet
world (``hrl_search_sim.world``) renders this model's state; the headless missions
(``hrl_search_core.mission``) run it directly, thousands of times.

The random streams: a world of seed ``s`` draws its dynamics from the second of the three
streams of ``np.random.SeedSequence(s).spawn(3)``; the first lays the scene out and the
third makes noise frames, so rendering or a sensor fault never changes where fire goes.
The dynamics stream splits in two (:func:`dynamics_rngs`): the fire draws one uniform per
(burning block, neighbour) pair, in block order; the harm draws one per live robot in a
burning block, in building order. So the fire of a seed is the same whatever the robots
do (missions of different team policies paired by seed share it), and the same seed
gives the same ignitions and destructions with and without rendering.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum

from hrl_search_core.building import BlockId, Building
from hrl_search_core.vocabulary import Move
import numpy as np


class SensorFault(enum.IntEnum):
    """What a robot's camera returns; falsy when the camera works."""

    NONE = 0  # the camera renders the scene
    NOISE = 1  # frames are uniform random noise, as from a broken cable or sensor
    BLACK = 2  # frames are black, as from a covered or dead lens


@dataclass(frozen=True)
class DynamicsParams:
    """Tunables of the world's dynamics; validated on construction."""

    destroy_probability: float = 0.02
    """Chance per step that a robot in a burning block is destroyed [0, 1]."""
    energy_per_move: float = 0.01
    """Battery spent by one Left/Right/Straight/Back move, blocked or not [fraction of full]."""
    energy_per_stay: float = 0.002
    """Battery spent by one Stay [fraction of full]."""
    fire_spread_per_step: float | None = None
    """Chance that fire spreads to a neighbour per step; None takes the building's [0, 1]."""

    def __post_init__(self) -> None:
        """
        Check every field.

        :raises ValueError: naming the first field out of range.
        """
        for name in ('destroy_probability', 'energy_per_move', 'energy_per_stay'):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f'{name} must be in [0, 1], got {value}')
        if self.fire_spread_per_step is not None and not 0.0 <= self.fire_spread_per_step <= 1.0:
            raise ValueError(f'fire_spread_per_step must be in [0, 1] or None, '
                             f'got {self.fire_spread_per_step}')


@dataclass(frozen=True)
class RobotState:
    """What the world knows about one robot."""

    name: str
    """Robot name from the building file."""
    position: BlockId
    """Block the robot is in, ``(partition, block)``."""
    energy: float
    """Battery left [fraction of full, 0..1]."""
    alive: bool
    """False once the robot has been destroyed (by fire or by fault injection)."""
    frozen: bool
    """True while the robot is hung (fault injection): it ignores moves and sends no frames."""
    sensor_fault: SensorFault
    """What its camera returns; ``SensorFault.NONE`` (falsy) when it works."""


@dataclass(frozen=True)
class StepResult:
    """What changed in one world step."""

    ignited: tuple[BlockId, ...]
    """Blocks that caught fire in this step, sorted."""
    destroyed: tuple[str, ...]
    """Robots the fire destroyed in this step, in building order."""


@dataclass
class _Body:
    name: str
    position: BlockId
    energy: float = 1.0
    alive: bool = True
    frozen: bool = False
    sensor_fault: SensorFault = SensorFault.NONE


def world_seeds(seed: int) -> tuple[np.random.SeedSequence, ...]:
    """Return the (layout, dynamics, noise) seed sequences of a world of seed ``seed``."""
    return tuple(np.random.SeedSequence(seed).spawn(3))


@dataclass(frozen=True)
class DynamicsRngs:
    """The two generators of a world's dynamics."""

    fire: np.random.Generator
    """Fire spread draws; they depend on the fire only."""
    harm: np.random.Generator
    """Destruction draws of robots in burning blocks."""


def dynamics_rngs(dynamics: int | np.random.SeedSequence) -> DynamicsRngs:
    """
    Return the generators a world steps its dynamics with.

    :param dynamics: the world's seed, or its dynamics seed sequence (``world_seeds(s)[1]``).
    """
    seq = world_seeds(dynamics)[1] if isinstance(dynamics, int) else dynamics
    fire, harm = seq.spawn(2)
    return DynamicsRngs(np.random.default_rng(fire), np.random.default_rng(harm))


class WorldModel:
    """
    The true state of a burning building and its robots, stepped without rendering.

    :param building: the checked building.
    :param params: dynamics tunables; defaults to ``DynamicsParams()``.
    :param hazards: blocks burning at the start; None takes the building file's.
    :param survivors: blocks holding a survivor; None takes the building file's.
    :raises KeyError: if a given block is not in the building.
    """

    def __init__(self, building: Building, params: DynamicsParams | None = None,
                 hazards: tuple[BlockId, ...] | None = None,
                 survivors: tuple[BlockId, ...] | None = None) -> None:
        """Start with the initial fire, the survivors, and every robot in its start block."""
        self.building = building
        self.params = params if params is not None else DynamicsParams()
        self.spread = (building.fire_spread_per_step if self.params.fire_spread_per_step is None
                       else self.params.fire_spread_per_step)
        self.steps = 0
        """World steps taken since the start."""
        self._blocks = building.blocks
        self._neighbours = {block: building.neighbours(block) for block in self._blocks}
        self.burning: set[BlockId] = set()
        """Blocks on fire (HAZARDOUS)."""
        for block in building.hazards if hazards is None else hazards:
            self.ignite(block)
        self.survivors: frozenset[BlockId] = frozenset(
            building.survivors if survivors is None else survivors)
        """Blocks holding a survivor (survivors do not move and are not lost to fire)."""
        unknown = self.survivors - set(self._blocks)
        if unknown:
            raise KeyError(f'survivor blocks {sorted(unknown)} are not in the building')
        self._bodies = {robot.name: _Body(robot.name, robot.start)
                        for robot in building.robots}

    # -- time ------------------------------------------------------------------------------

    def step(self, rngs: DynamicsRngs) -> StepResult:
        """
        Advance the world by one step: spread fire, then destroy robots in burning blocks.

        Every block burning at the start of the step ignites each of its
        not-yet-burning neighbours (``Building.neighbours``: fire passes doors,
        not walls) with the fire-spread probability; blocks ignited in this
        step spread only from the next step on. Then every live robot in a
        burning block is destroyed with ``destroy_probability``.

        :param rngs: the world's dynamics streams (see the module docstring).
        :return: the blocks ignited and robots destroyed in this step.
        """
        self.steps += 1
        pairs = [(block, n) for block in self._blocks if block in self.burning
                 for n in self._neighbours[block]]
        # One vector draw gives the same numbers as one scalar draw per pair.
        draws = rngs.fire.random(len(pairs))
        ignited = sorted({n for (_, n), draw in zip(pairs, draws)
                          if draw < self.spread and n not in self.burning})
        self.burning.update(ignited)
        destroyed = []
        for body in self._bodies.values():
            if body.alive and body.position in self.burning:
                if rngs.harm.random() < self.params.destroy_probability:
                    body.alive = False
                    destroyed.append(body.name)
        return StepResult(tuple(ignited), tuple(destroyed))

    # -- robots ----------------------------------------------------------------------------

    def move(self, robot_name: str, action: Move | int) -> BlockId:
        """
        Execute one move command of a robot.

        A move goes one block, by the building's move rules; a move into a wall
        leaves the robot in place but still costs ``energy_per_move``. Stay
        costs ``energy_per_stay``. A robot that is destroyed, frozen or out of
        energy does not move and spends nothing.

        :param robot_name: a robot of the building.
        :param action: one of :class:`hrl_search_core.building.Move` (1-5).
        :return: the robot's block after the move.
        :raises KeyError: if there is no such robot.
        :raises ValueError: if ``action`` is not 1-5.
        """
        body = self._body(robot_name)
        action = Move(action)
        if not body.alive or body.frozen or body.energy <= 0.0:
            return body.position
        cost = (self.params.energy_per_stay if action is Move.STAY
                else self.params.energy_per_move)
        body.energy = max(0.0, body.energy - cost)
        body.position = self.building.move(body.position, action)
        return body.position

    def place(self, robot_name: str, block: BlockId) -> None:
        """
        Put a robot straight into a block, for scenario set-up and tests; costs no energy.

        :raises KeyError: if there is no such robot or block.
        """
        body = self._body(robot_name)
        if block not in self._neighbours:
            raise KeyError(f'no block {block} in building {self.building.name!r}')
        body.position = block

    def robot_state(self, robot_name: str) -> RobotState:
        """
        Return a snapshot of one robot's state.

        :raises KeyError: if there is no such robot.
        """
        b = self._body(robot_name)
        return RobotState(b.name, b.position, b.energy, b.alive, b.frozen, b.sensor_fault)

    @property
    def robot_names(self) -> list[str]:
        """Return the robots' names in building order."""
        return list(self._bodies)

    def sees(self, robot_name: str) -> bool:
        """Return True when the robot's camera sends frames: alive and not hung."""
        body = self._body(robot_name)
        return body.alive and not body.frozen

    # -- scene edits and fault injection ---------------------------------------------------

    def ignite(self, block: BlockId) -> bool:
        """
        Set a block on fire; return True if it was not burning before.

        :raises KeyError: if the block is not in the building.
        """
        if block not in self._neighbours:
            raise KeyError(f'no block {block} in building {self.building.name!r}')
        if block in self.burning:
            return False
        self.burning.add(block)
        return True

    def destroy(self, robot_name: str) -> bool:
        """
        Destroy a robot; return True if it was alive.

        :raises KeyError: if there is no such robot.
        """
        body = self._body(robot_name)
        was_alive, body.alive = body.alive, False
        return was_alive

    def freeze(self, robot_name: str, frozen: bool = True) -> None:
        """
        Hang a robot (it ignores moves, sends no frames) or, with ``frozen=False``, thaw it.

        :raises KeyError: if there is no such robot.
        """
        self._body(robot_name).frozen = frozen

    def drain_battery(self, robot_name: str, energy: float = 0.0) -> None:
        """
        Set a robot's battery to ``energy`` (default empty); an empty robot cannot move.

        :raises KeyError: if there is no such robot.
        :raises ValueError: if ``energy`` is outside [0, 1].
        """
        if not 0.0 <= energy <= 1.0:
            raise ValueError(f'energy must be in [0, 1], got {energy}')
        body = self._body(robot_name)
        body.energy = min(body.energy, energy)

    def sensor_fault(self, robot_name: str, kind: SensorFault = SensorFault.NOISE) -> None:
        """
        Break (or, with ``SensorFault.NONE``, repair) a robot's camera.

        :raises KeyError: if there is no such robot.
        """
        self._body(robot_name).sensor_fault = SensorFault(kind)

    def clear_faults(self, robot_name: str) -> None:
        """
        Undo freeze and sensor faults (a destroyed robot stays destroyed).

        :raises KeyError: if there is no such robot.
        """
        body = self._body(robot_name)
        body.frozen = False
        body.sensor_fault = SensorFault.NONE

    def _body(self, name: str) -> _Body:
        try:
            return self._bodies[name]
        except KeyError:
            raise KeyError(f'no robot {name!r}; robots: {", ".join(self._bodies)}') from None


def draw_truth(building: Building, rng: np.random.Generator
               ) -> tuple[tuple[BlockId, ...], tuple[BlockId, ...]]:
    """
    Draw a mission's initial fire and survivors: one per goal, fire as the file has it.

    One survivor per goal the team knows of, as many burning blocks as the building file
    lists (a file may list no survivors, only ``goals:``).

    Survivor k is drawn from goal k's prior (``building.goal_priors``), so the team's
    priors are the distribution the survivors come from (a uniform prior, the default,
    draws uniformly); a block already holding a survivor is left out and the prior
    renormalised over the rest (uniform over the rest if it has no mass left). Fire then
    starts in blocks drawn uniformly among those no robot starts in and no survivor lies
    in (a robot may not start in fire, no survivor starts in a burning block).

    :param building: the building (its file's truth gives only the counts).
    :param rng: the mission's truth stream.
    :return: (burning blocks, survivor blocks), each sorted.
    """
    blocks = building.blocks
    survivors: list[BlockId] = []
    for k in range(building.n_goals):
        weights = np.array([0.0 if block in survivors else building.goal_prior(k, block)
                            for block in blocks])
        if not weights.sum() > 0.0:
            weights = np.array([0.0 if block in survivors else 1.0 for block in blocks])
        if not weights.sum() > 0.0:
            break  # more survivors than blocks
        survivors.append(blocks[int(rng.choice(len(blocks), p=weights / weights.sum()))])
    starts = {robot.start for robot in building.robots}
    free = [block for block in blocks if block not in starts and block not in survivors]
    n_fire = min(len(building.hazards), len(free))
    fire = [free[i] for i in rng.choice(len(free), size=n_fire, replace=False)]
    return tuple(sorted(fire)), tuple(sorted(survivors))
