"""Tests of the PyBullet burning-building world (pure, no ROS)."""

from collections.abc import Iterator
import time

from hrl_search_core.building import Building, embedded_building_path, load_building
from hrl_search_core.vocabulary import Move
from hrl_search_core.world_model import dynamics_rngs, DynamicsParams, WorldModel
from hrl_search_sim.world import (BurningBuildingWorld, Distractor, RobotDestroyedError,
                                  SensorFault, WorldParams)
import numpy as np
import pytest


@pytest.fixture(scope='module')
def paper() -> Building:
    return load_building()


@pytest.fixture
def world(paper: Building) -> Iterator[BurningBuildingWorld]:
    with BurningBuildingWorld(paper, WorldParams(seed=3)) as built:
        yield built


@pytest.mark.parametrize('name', ['paper', 'large'])
def test_world_builds_and_renders(name: str) -> None:
    building = load_building(embedded_building_path(name))
    with BurningBuildingWorld(building, WorldParams(seed=1)) as world:
        assert world.body_count < 60, 'keep the scene light'
        truth = world.ground_truth()
        assert set(truth.blocks) == set(building.blocks)
        for block in building.hazards:
            assert truth.blocks[block].burning
        for block in building.survivors:
            assert truth.blocks[block].survivor
        for robot in building.robots:
            frame = world.render(robot.name)
            assert frame.shape == (120, 160, 3)
            assert frame.dtype == np.uint8
            assert frame.mean() > 20, 'a rendered frame shows the lit floor, not black'
            assert truth.robots[robot.name].position == robot.start


def test_render_size_is_a_parameter(paper: Building) -> None:
    with BurningBuildingWorld(paper, WorldParams(camera_width=64, camera_height=48)) as world:
        assert world.render('member_1').shape == (48, 64, 3)


def test_render_is_fast(world: BurningBuildingWorld) -> None:
    world.render('member_1')
    start = time.perf_counter()
    for _ in range(20):
        world.render('member_1')
    per_frame = (time.perf_counter() - start) / 20
    assert per_frame < 0.05, f'{1000 * per_frame:.1f} ms per 160x120 frame'


def test_rendering_is_deterministic_per_seed(paper: Building) -> None:
    with BurningBuildingWorld(paper, WorldParams(seed=5)) as a, \
            BurningBuildingWorld(paper, WorldParams(seed=5)) as b:
        for robot in paper.robot_names:
            assert np.array_equal(a.render(robot), b.render(robot))


def test_moves_follow_building_rules(paper: Building) -> None:
    rng = np.random.default_rng(0)
    with BurningBuildingWorld(paper, WorldParams(energy_per_move=0.001)) as world:
        for step in range(200):
            before = world.robot_state('member_1').position
            action = Move(int(rng.integers(1, 6)))
            after = world.move('member_1', action)
            assert after == paper.move(before, action), f'step {step}: {before} {action.name}'
            assert world.robot_state('member_1').position == after


def test_blocked_move_stays_and_spends_energy(world: BurningBuildingWorld) -> None:
    assert world.robot_state('member_1').position == (1, 1)
    assert world.move('member_1', Move.LEFT) == (1, 1)
    assert world.move('member_1', Move.STRAIGHT) == (1, 1)
    assert world.robot_state('member_1').energy == pytest.approx(
        1.0 - 2 * world.params.energy_per_move)


def test_energy_drops_per_move_and_stay(world: BurningBuildingWorld) -> None:
    world.move('member_3', Move.STAY)
    assert world.robot_state('member_3').energy == pytest.approx(1 - world.params.energy_per_stay)
    assert world.move('member_3', Move.RIGHT) == (2, 2)
    assert world.robot_state('member_3').energy == pytest.approx(
        1 - world.params.energy_per_stay - world.params.energy_per_move)


def test_moving_changes_the_view(world: BurningBuildingWorld) -> None:
    before = world.render('member_1')
    world.move('member_1', Move.RIGHT)
    assert not np.array_equal(before, world.render('member_1'))


def _fire_history(building: Building, seed: int) -> list[tuple]:
    params = WorldParams(seed=seed, fire_spread_per_step=0.2, destroy_probability=0.3)
    with BurningBuildingWorld(building, params) as world:
        history = []
        for _ in range(25):
            result = world.step()
            history.append((result.ignited, result.destroyed))
        return history


def test_fire_spread_is_deterministic_per_seed(paper: Building) -> None:
    first = _fire_history(paper, 11)
    assert first == _fire_history(paper, 11)
    assert any(ignited for ignited, _ in first)
    assert first != _fire_history(paper, 12)


def test_fire_spreads_only_to_neighbours(paper: Building) -> None:
    params = WorldParams(seed=2, fire_spread_per_step=0.3)
    with BurningBuildingWorld(paper, params) as world:
        burning = set(paper.hazards)
        bodies = world.body_count
        for step in range(15):
            result = world.step()
            for block in result.ignited:
                assert block not in burning
                assert any(block in paper.neighbours(b) for b in burning), f'step {step}'
            burning |= set(result.ignited)
            truth = world.ground_truth()
            assert {b for b, t in truth.blocks.items() if t.burning} == burning
        assert world.body_count > bodies, 'newly burning blocks get flames'


def test_no_spread_with_zero_probability(paper: Building) -> None:
    with BurningBuildingWorld(paper, WorldParams(fire_spread_per_step=0.0)) as world:
        for _ in range(50):
            assert world.step().ignited == ()


def test_fire_destroys_robots_in_burning_blocks(paper: Building) -> None:
    params = WorldParams(destroy_probability=1.0, fire_spread_per_step=0.0)
    with BurningBuildingWorld(paper, params) as world:
        # No robot starts in fire (the building file refuses it): member_1 drives into 1.3.
        assert world.move('member_1', Move.BACK) == (1, 3)
        result = world.step()
        assert result.destroyed == ('member_1',)
        state = world.robot_state('member_1')
        assert not state.alive
        with pytest.raises(RobotDestroyedError):
            world.render('member_1')
        assert world.move('member_1', Move.RIGHT) == (1, 3)
        assert world.robot_state('member_2').alive


def test_destroy_injection(world: BurningBuildingWorld) -> None:
    world.destroy('member_1')
    assert not world.robot_state('member_1').alive
    assert not world.ground_truth().robots['member_1'].alive
    with pytest.raises(RobotDestroyedError):
        world.render('member_1')


def test_freeze_injection(world: BurningBuildingWorld) -> None:
    world.freeze('member_1')
    assert world.robot_state('member_1').frozen
    assert world.move('member_1', Move.RIGHT) == (1, 1)
    assert world.robot_state('member_1').energy == 1.0
    world.freeze('member_1', False)
    assert world.move('member_1', Move.RIGHT) == (1, 2)


def test_drain_battery_injection(world: BurningBuildingWorld) -> None:
    world.drain_battery('member_1')
    assert world.robot_state('member_1').energy == 0.0
    assert world.move('member_1', Move.RIGHT) == (1, 1), 'an empty robot cannot move'
    with pytest.raises(ValueError):
        world.drain_battery('member_1', 1.5)


def test_sensor_fault_injection(world: BurningBuildingWorld) -> None:
    world.sensor_fault('member_1', SensorFault.BLACK)
    assert world.robot_state('member_1').sensor_fault is SensorFault.BLACK
    assert not world.render('member_1').any()
    world.sensor_fault('member_1', SensorFault.NOISE)
    noise = world.render('member_1')
    assert noise.shape == (120, 160, 3)
    assert np.abs(np.diff(noise.astype(int), axis=1)).mean() > 50
    world.clear_faults('member_1')
    state = world.robot_state('member_1')
    assert not state.sensor_fault and not state.frozen
    assert np.abs(np.diff(world.render('member_1').astype(int), axis=1)).mean() < 20


def test_scene_edits(world: BurningBuildingWorld) -> None:
    world.add_distractor((1, 1), Distractor.SMOKE)
    truth = world.ground_truth().blocks[(1, 1)]
    assert truth.smoke and not truth.burning
    world.ignite((1, 1))
    truth = world.ground_truth().blocks[(1, 1)]
    assert truth.burning and 'smoke' not in truth.distractors
    assert truth.light >= world.params.fire_light
    world.set_light((1, 2), 0.4)
    assert world.ground_truth().blocks[(1, 2)].light == 0.4
    world.place('member_1', (2, 7))
    assert world.robot_state('member_1').position == (2, 7)
    with pytest.raises(KeyError):
        world.place('member_1', (9, 9))
    with pytest.raises(KeyError):
        world.render('nobody')


@pytest.mark.parametrize('field, value', [
    ('camera_width', 2), ('destroy_probability', 1.5), ('energy_per_move', -0.1),
    ('distractor_density', 2.0), ('light_range', (1.5, 0.5)), ('fire_spread_per_step', 3.0),
    ('block_size', 1.0), ('seed', -1), ('camera_fov_deg', 200.0)])
def test_params_are_validated(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        WorldParams(**{field: value})


def test_pure_model_steps_the_same_fire_as_the_rendered_world(paper: Building) -> None:
    params = WorldParams(seed=11, fire_spread_per_step=0.2, destroy_probability=0.3)
    model = WorldModel(paper, DynamicsParams(fire_spread_per_step=0.2, destroy_probability=0.3))
    rng = dynamics_rngs(11)
    with BurningBuildingWorld(paper, params) as world:
        for step in range(25):
            for name in paper.robot_names:  # rendering draws layout and noise, not dynamics
                if world.robot_state(name).alive:
                    world.render(name)
            expected = world.step()
            assert model.step(rng) == expected, f'step {step}'
            assert model.burning == world.model.burning
        assert model.burning != set(paper.hazards), 'the fire spread in the run'
