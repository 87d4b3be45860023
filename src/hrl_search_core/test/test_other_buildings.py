"""
Buildings of shapes the embedded ones are not: an L, a ring, a comb, a hall, a U, wards, an H.

``ell.yaml`` (no goals: the count only; a robot beside the fire; nobody starts in one
partition), ``ring.yaml`` (four partitions, three robots with names of their own, goal
priors on blocks and a partition), ``comb.yaml`` (four robots in two partitions, ``goals:
3``), ``hall.yaml`` (two wings over a hall a fire cuts in two, four robots, ``goals: 2``),
``yard.yaml`` (a U of three partitions, the wings joined only through the range between
them, four robots, ``goals: 2``), ``wards.yaml`` (partitions of 6, 4 and 3 blocks, four
robots, ``goals: 2``) and ``quad.yaml`` (an H of four partitions, four robots, ``goals: 2``:
the leader plans with robots alike). Each loads, every block can be reached, no robot
starts in fire (the file's truth or a drawn one), headless missions end and are paired by
seed, and a malformed copy is refused with its line and reason.
"""

from collections import deque
from pathlib import Path

from hrl_search_core.building import Building, BuildingError, load_building, parse_building
from hrl_search_core.mission.runner import MissionConfig, MissionResult, run_mission
from hrl_search_core.mission.sensor_model import SensorModel
from hrl_search_core.mission.team_policies import prepare, Tables
from hrl_search_core.world_model import draw_truth
import numpy as np
import pytest

HERE = Path(__file__).parent / 'buildings'
NAMES = ('ell', 'ring', 'comb', 'hall', 'yard', 'wards', 'quad')
SEEDS = range(4)
ENDINGS = {'all survivors found', 'all robots lost', 'timeout'}
CONFIG = MissionConfig(time_limit_s=400.0)


@pytest.fixture(scope='module')
def sensor() -> SensorModel:
    return SensorModel.load()


@pytest.fixture(scope='module', params=NAMES)
def building(request: pytest.FixtureRequest) -> Building:
    return load_building(HERE / f'{request.param}.yaml')


def test_the_shapes_are_what_their_files_say(building: Building) -> None:
    shape = {'ell': (3, 4, 3, 2), 'ring': (4, 4, 3, 2), 'comb': (2, 6, 4, 3),
             'hall': (3, 6, 4, 2), 'yard': (3, 6, 4, 2),
             'wards': (3, 6, 4, 2), 'quad': (4, 5, 4, 2)}[building.name]
    assert (building.n_partitions, building.blocks_per_partition, len(building.robots),
            building.n_goals) == shape
    if building.name == 'ell':  # no goals: one uniform prior per survivor
        assert all(len(set(prior)) == 1 for prior in building.goal_priors)
    if building.name == 'ring':
        assert building.robot_names == ['scout_a', 'scout_b', 'scout_c']
        assert building.goal_prior(0, (3, 4)) == 0.5 and building.partition_prior(1, 4) == 1.0


def test_every_block_can_be_reached_from_every_start(building: Building) -> None:
    for robot in building.robots:
        seen = {robot.start}
        todo = deque([robot.start])
        while todo:
            for block in building.neighbours(todo.popleft()):
                if block not in seen:
                    seen.add(block)
                    todo.append(block)
        assert seen == set(building.blocks), (robot.name, set(building.blocks) - seen)


def test_no_robot_starts_in_fire_in_the_file_or_in_a_drawn_truth(building: Building) -> None:
    starts = {robot.start for robot in building.robots}
    assert not starts & set(building.hazards)
    # the audit's case: a robot beside a burning block (it may not start in one)
    assert any(set(building.neighbours(start)) & set(building.hazards) for start in starts)
    for seed in range(20):
        fire, survivors = draw_truth(building, np.random.default_rng(seed))
        assert len(fire) == len(building.hazards) and len(survivors) == len(building.survivors)
        assert not starts & set(fire) and not set(survivors) & set(fire)


def _fires(result: MissionResult, until: float) -> list[tuple[float, str, str]]:
    return [event for event in result.events if event[1] == 'fire' and event[0] <= until]


def test_missions_end_and_are_paired_by_seed(building: Building, sensor: SensorModel) -> None:
    tables = Tables(building, None)
    results = {name: [run_mission(building, seed, prepare(name, tables), sensor, CONFIG)
                      for seed in SEEDS] for name in ('greedy', 'random')}
    for name, runs in results.items():
        for seed, result in zip(SEEDS, runs):
            assert result.seed == seed and result.exit_reason in ENDINGS, (name, result)
            assert result.sim_time_s <= CONFIG.time_limit_s
            assert result.survivors_total == len(building.survivors)
            assert 0 <= result.survivors_found <= result.survivors_total
            assert result.robots_lost <= len(building.robots)
            assert (result.exit_reason == 'all survivors found') == result.all_found
            # every robot's first order is its start partition, by the building's name for it
            for robot in building.robots:
                initial = f'{robot.name}: partition {robot.start[0]} (rule-initial)'
                assert ('order', initial) in {(e[1], e[2]) for e in result.events}, (
                    name, seed, result.events[:8])
    for greedy, random in zip(results['greedy'], results['random']):
        until = min(greedy.sim_time_s, random.sim_time_s)
        assert _fires(greedy, until) == _fires(random, until), 'same seed, same fire'
    # The building can be won: a baseline finds all (on quad greedy never does with the
    # file's fire, its members trapped behind it in 3.1; docs/results.md).
    assert any(r.all_found for runs in results.values() for r in runs), 'never found all'


def test_the_live_team_policy_finds_all_in_the_ell(sensor: SensorModel) -> None:
    ell = load_building(HERE / 'ell.yaml')
    proposed = prepare('proposed', Tables(ell, None))
    results = [run_mission(ell, seed, proposed, sensor, CONFIG) for seed in SEEDS]
    assert all(r.exit_reason in ENDINGS for r in results)
    assert sum(r.all_found for r in results) >= 3, [r.exit_reason for r in results]


# One line of each file made wrong: (building, the line's text, its replacement, reason).
MALFORMED = [
    ('ell', '  - {name: member_2, start: [2, 1]}', '  - {name: member_2, start: [2, 2]}',
     'robot member_2 starts in block 2.2, which burns at the start'),
    ('ell', '  2.1 2.2 .   .   .   .', '  2.1 2.2 2.6 .   .   .',
     'blocks of partition 2 must be numbered 1..n without gaps, got \\[1, 2, 3, 4, 6\\]'),
    ('ring', '  - {name: scout_b, start: [2, 3]}', '  - {name: scout_b, start: [2, 9]}',
     'robot start \\[2, 9\\] is not a block'),
    ('ring', '  - {partitions: [4]}            # goal 2: somewhere in partition 4',
     '  - {partitions: [5]}', 'goal partition 5 is not a partition'),
    ('comb', 'goals: 3', 'goals: 2', 'goals names 2 goals and survivors lists 3'),
    ('comb', 'survivors: [[2, 4], [1, 6], [2, 5]]', 'survivors: [[2, 4], [1, 6], [2, 4]]',
     'survivor \\[2, 4\\] is listed twice'),
]


@pytest.mark.parametrize('name, line_text, replacement, reason', MALFORMED)
def test_a_malformed_copy_is_refused_with_line_and_reason(
        name: str, line_text: str, replacement: str, reason: str) -> None:
    lines = (HERE / f'{name}.yaml').read_text(encoding='utf-8').splitlines()
    number = lines.index(line_text) + 1
    lines[number - 1] = replacement
    with pytest.raises(BuildingError, match=f'^bad-{name}.yaml:{number}: .*{reason}'):
        parse_building('\n'.join(lines) + '\n', source=f'bad-{name}.yaml')
