"""Tests of the pure world model: fire, destruction, energy, moves, faults, truth draws."""

from hrl_search_core.building import Building, load_building, parse_building
from hrl_search_core.vocabulary import Move
from hrl_search_core.world_model import (
    draw_truth, dynamics_rngs, DynamicsParams, SensorFault, WorldModel)
import numpy as np
import pytest


@pytest.fixture(scope='module')
def paper() -> Building:
    return load_building()


def test_certain_fire_reaches_exactly_the_neighbours(paper: Building) -> None:
    model = WorldModel(paper, DynamicsParams(fire_spread_per_step=1.0, destroy_probability=0.0))
    result = model.step(dynamics_rngs(0))
    # 1.3 reaches 1.1, 1.4, 1.5; 2.5 reaches 2.3, 2.6, 2.7 (Fig. 3 moves, no door between).
    assert result.ignited == ((1, 1), (1, 4), (1, 5), (2, 3), (2, 6), (2, 7))
    assert model.burning == {(1, 3), (2, 5), *result.ignited}
    assert result.destroyed == ()


def test_certain_destruction_takes_the_robot_in_fire(paper: Building) -> None:
    model = WorldModel(paper, DynamicsParams(fire_spread_per_step=0.0, destroy_probability=1.0))
    # No robot starts in fire (the building file refuses it): member_1 drives into 1.3.
    assert model.move('member_1', Move.BACK) == (1, 3)
    assert model.step(dynamics_rngs(0)).destroyed == ('member_1',)
    assert not model.robot_state('member_1').alive and not model.sees('member_1')
    assert model.move('member_1', Move.RIGHT) == (1, 3), 'a wreck does not move'


def test_moves_cost_energy_and_faults_stop_them(paper: Building) -> None:
    model = WorldModel(paper)
    assert model.move('member_1', Move.RIGHT) == (1, 2)
    assert model.move('member_1', Move.STAY) == (1, 2)
    assert model.robot_state('member_1').energy == pytest.approx(1 - 0.01 - 0.002)
    model.freeze('member_1')
    assert model.move('member_1', Move.LEFT) == (1, 2) and not model.sees('member_1')
    model.clear_faults('member_1')
    model.sensor_fault('member_1', SensorFault.BLACK)
    assert model.sees('member_1'), 'a broken camera still sends (black) frames'
    model.drain_battery('member_1')
    assert model.move('member_1', Move.LEFT) == (1, 2), 'an empty robot cannot move'


def test_same_stream_same_fire(paper: Building) -> None:
    def history(seed: int) -> list[object]:
        model = WorldModel(paper, DynamicsParams(fire_spread_per_step=0.2))
        rng = dynamics_rngs(seed)
        return [model.step(rng) for _ in range(30)]
    assert history(4) == history(4)
    assert history(4) != history(5)


def test_drawn_truth_keeps_robots_out_of_fire(paper: Building) -> None:
    starts = {robot.start for robot in paper.robots}
    seen = set()
    for seed in range(50):
        fire, survivors = draw_truth(paper, np.random.default_rng(seed))
        assert len(fire) == len(paper.hazards) and len(survivors) == len(paper.survivors)
        assert not starts & set(fire) and not set(fire) & set(survivors)
        seen.add((fire, survivors))
    assert len(seen) > 40, 'draws differ between seeds'


def test_a_file_of_goals_alone_draws_one_survivor_per_goal() -> None:
    # Survivors are the sim's to know: a file may give only what the team knows.
    building = parse_building("""
name: goals-only
grid: |
  1.1 1.2 2.1 2.2
doors: [[[1, 2], [2, 1]]]
goals: [{partitions: [2]}, any]
hazards: []
survivors: []
robots:
  - {name: member_1, start: [1, 1]}
""")
    for seed in range(20):
        _, survivors = draw_truth(building, np.random.default_rng(seed))
        assert len(survivors) == 2 and len(set(survivors)) == 2
        assert any(block[0] == 2 for block in survivors), 'goal 1 lies in partition 2'


def test_given_truth_overrides_the_file(paper: Building) -> None:
    model = WorldModel(paper, hazards=((2, 2),), survivors=((1, 1),))
    assert model.burning == {(2, 2)} and model.survivors == {(1, 1)}
    with pytest.raises(KeyError):
        WorldModel(paper, survivors=((9, 9),))


def test_fire_does_not_depend_on_what_robots_do(paper: Building) -> None:
    params = DynamicsParams(fire_spread_per_step=0.1, destroy_probability=0.5)
    still, moved = WorldModel(paper, params), WorldModel(paper, params)
    moved.place('member_2', (2, 2))
    a, b = dynamics_rngs(8), dynamics_rngs(8)
    fire_a = [still.step(a).ignited for _ in range(40)]
    fire_b = [moved.step(b).ignited for _ in range(40)]
    assert fire_a == fire_b and any(fire_a)
