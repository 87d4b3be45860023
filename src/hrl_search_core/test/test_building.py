"""Building files: the move rules of Fig. 3, and refusal of malformed files with the line."""

from pathlib import Path
import random
import re

from hrl_search_core.building import (
    BuildingError, default_building_path, embedded_building_path, goal_found_at,
    likely_partition, load_building, Move, parse_building)
import pytest

PAPER = load_building()
BUILDINGS = Path(__file__).parent / 'buildings'

MINIMAL = """name: tiny
grid: |
  1.1 1.2 2.1
  .   .   2.2
doors: [[[1, 2], [2, 1]]]
robots:
  - {name: member_1, start: [1, 1]}
"""


@pytest.mark.parametrize('start, action, end', [
    ((1, 2), Move.LEFT, (1, 1)),        # (i) left from block 2 reaches block 1
    ((1, 1), Move.LEFT, (1, 1)),        # (ii) left from block 1 of partition 1 stays
    ((1, 3), Move.RIGHT, (1, 4)),       # (iii) right from block 3 reaches block 4
    ((1, 4), Move.STRAIGHT, (1, 2)),    # (iv) front from block 4 reaches block 2
    ((1, 5), Move.BACK, (1, 7)),        # (v) back from block 5 reaches block 7
    ((1, 6), Move.BACK, (1, 7)),        # (v) back from block 6 reaches block 7
    ((1, 7), Move.RIGHT, (2, 7)),       # the partitions' blocks 7 touch (member case D)
    ((2, 7), Move.LEFT, (1, 7)),
    ((1, 2), Move.RIGHT, (1, 2)),       # wall between 1.2 and 2.1: no door
    ((1, 7), Move.BACK, (1, 7)),        # off the grid
    ((2, 7), Move.STRAIGHT, (2, 5)),
    ((1, 4), Move.STAY, (1, 4)),
])
def test_paper_moves(start: tuple[int, int], action: Move, end: tuple[int, int]) -> None:
    assert PAPER.move(start, action) == end


def test_paper_building_sizes() -> None:
    assert (PAPER.n_partitions, PAPER.blocks_per_partition, len(PAPER.robots),
            len(PAPER.survivors)) == (2, 7, 3, 2)
    assert PAPER.neighbours((1, 7)) == [(1, 6), (2, 7)]
    assert default_building_path().name == 'paper.yaml'


def test_large_building_is_larger() -> None:
    large = load_building(embedded_building_path('large'))
    assert large.n_partitions >= 3 and len(large.robots) >= 4


def test_door_joins_neighbours() -> None:
    tiny = parse_building(MINIMAL)
    assert tiny.move((1, 2), Move.RIGHT) == (2, 1)
    assert tiny.move((1, 1), Move.BACK) == (1, 1)
    assert tiny.move((2, 2), Move.STRAIGHT) == (2, 1)


@pytest.mark.parametrize('text, line, reason', [
    (MINIMAL.replace('[2, 1]]]', '[3, 1]]]'), 5, 'door end \\[3, 1\\] is not a block'),
    (MINIMAL.replace('start: [1, 1]', 'start: [1, 9]'), 7, 'robot start \\[1, 9\\] is not'),
    (MINIMAL + '  - {name: member_1, start: [1, 2]}\n', 8, "two robots are named 'member_1'"),
    (MINIMAL + 'survivors: [[2, 5]]\n', 8, 'survivor \\[2, 5\\] is not a block'),
    (MINIMAL + 'survivors: [[2, 2], [1, 2], [2, 2]]\n', 8,
     'survivor \\[2, 2\\] is listed twice'),
    (MINIMAL + 'hazards:\n  - [1, 2]\n  - [1, 2]\n', 10, 'hazard \\[1, 2\\] is listed twice'),
    (MINIMAL.replace('.   .   2.2', 'x.1 .   2.2'), 4, "grid cell 'x.1'"),
    # grid errors name the row of the block out of place
    (MINIMAL.replace('.   .   2.2', '.   .   2.3'), 4, 'blocks of partition 2 must be numbered'),
    (MINIMAL.replace('2.1\n', '3.1\n').replace('2.2', '3.2').replace('[2, 1]', '[3, 1]'), 3,
     'partitions must be numbered 1..r without gaps, got \\[1, 3\\]'),
    (MINIMAL.replace('name: tiny', 'name: tiny\ncolour: red'), 2, "unknown key 'colour'"),
    (MINIMAL.replace('[[[1, 2], [2, 1]]]', '[]'), 3,
     'block 2.1 cannot be reached from 1.1, where member_1 starts'),
    (MINIMAL.replace('[[[1, 2], [2, 1]]]', '[[[1, 1], [2, 2]]]'), 5, 'not side by side'),
    ('name: x\ngrid: [\n', 3, 'not valid YAML'),
])
def test_malformed_files_name_line_and_reason(text: str, line: int, reason: str) -> None:
    with pytest.raises(BuildingError, match=f'^bad.yaml:{line}: .*{reason}'):
        parse_building(text, source='bad.yaml')


def test_partitions_may_differ_in_size() -> None:
    # x (Bc's length) is the largest partition's size; numbers still run 1..n in each.
    uneven = parse_building(MINIMAL.replace('.   .   2.2', '.   .   .'))
    assert (uneven.blocks_per_partition, uneven.partition_size(1), uneven.partition_size(2)) \
        == (2, 2, 1)
    assert uneven.move((2, 1), Move.BACK) == (2, 1)
    wider = parse_building(MINIMAL.replace('.   .   2.2', '1.3 .   2.2'))
    assert (wider.blocks_per_partition, wider.partition_size(1), wider.partition_size(2)) \
        == (3, 3, 2)


def test_missing_robots_key() -> None:
    with pytest.raises(BuildingError, match="missing required key 'robots'"):
        parse_building('name: x\ngrid: |\n  1.1\n', source='bad.yaml')


def test_a_robot_starting_in_fire_is_refused_with_its_line() -> None:
    burning = MINIMAL + 'hazards: [[1, 1]]\n'
    # The line of the robot's start (line 7), in the file:line: format of every error.
    with pytest.raises(BuildingError, match='^bad.yaml:7: robot member_1 starts in block 1.1, '
                       'which burns at the start'):
        parse_building(burning, source='bad.yaml')


def test_the_paper_building_starts_no_robot_in_fire() -> None:
    assert [r.start for r in PAPER.robots] == [(1, 1), (1, 2), (2, 1)]
    assert not {r.start for r in PAPER.robots} & set(PAPER.hazards)


GOALS = MINIMAL + 'survivors: [[2, 2], [1, 1]]\n'


def test_goal_priors_by_partition_block_or_any() -> None:
    b = parse_building(GOALS + 'goals: [{partitions: [2]}, {blocks: [[1, 1], [1, 2]]}]\n')
    assert b.n_goals == 2
    assert b.goal_priors[0] == (0.0, 0.0, 0.5, 0.5)  # blocks 1.1 1.2 2.1 2.2
    assert b.goal_priors[1] == (0.5, 0.5, 0.0, 0.0)
    assert parse_building(GOALS + 'goals: [any, any]\n').goal_priors == ((0.25,) * 4,) * 2
    assert parse_building(GOALS + 'goals: 2\n').goal_priors == ((0.25,) * 4,) * 2
    # Without goals: the team knows how many survivors there are, not where.
    assert parse_building(GOALS).goal_priors == ((0.25,) * 4,) * 2
    assert PAPER.goal_priors[0][PAPER.blocks.index((2, 4))] == pytest.approx(1 / 7)


@pytest.mark.parametrize('goals, line, reason', [
    ('goals: [any]', 9, 'goals names 1 goals and survivors lists 2'),
    ('goals: [{partitions: [3]}, any]', 9, 'goal partition 3 is not a partition'),
    ('goals: [{blocks: [[1, 9]]}, any]', 9, 'goal block \\[1, 9\\] is not a block'),
    ('goals: [{rooms: [1]}, any]', 9, "unknown goal key 'rooms'"),
    ('goals: [{}, any]', 9, 'at least one partition or block'),
    ('goals: [7, any]', 9, 'a goal must be any'),
])
def test_malformed_goals_name_line_and_reason(goals: str, line: int, reason: str) -> None:
    with pytest.raises(BuildingError, match=f'^bad.yaml:{line}: .*{reason}'):
        parse_building(GOALS + goals + '\n', source='bad.yaml')


def test_goals_by_place_take_the_most_likely_open_goal() -> None:
    b = parse_building(MINIMAL + 'survivors: [[2, 2], [1, 1], [1, 2]]\n'
                       'goals: [{partitions: [2]}, {partitions: [1]}, any]\n')
    assert goal_found_at(b, (1, 1), [False, False, False]) == 1
    assert goal_found_at(b, (2, 1), [False, False, False]) == 0
    assert goal_found_at(b, (1, 2), [False, True, False]) == 2  # next most likely
    assert goal_found_at(b, (1, 2), [True, True, False]) == 2
    assert goal_found_at(b, (1, 2), [True, True, True]) is None
    uniform = parse_building(GOALS)
    assert goal_found_at(uniform, (2, 2), [False, False]) == 0  # ties: lowest index


def test_likely_partitions_follow_the_priors_and_spread_ties() -> None:
    assert [likely_partition(PAPER, k) for k in range(2)] == [2, 1]
    uniform = parse_building(GOALS)
    assert [likely_partition(uniform, k) for k in range(2)] == [1, 2]


def _mutants(texts: list[str], count: int, seed: int) -> list[str]:
    """Files a few edits away from real ones: a token put in, a line cut, dropped, repeated."""
    rng = random.Random(seed)
    tokens = ['', '-1', '0', '99', '1.5', 'null', '[]', '{}', '"x"', '[1]', '[[1, 2]]', 'true',
              '.nan', '1e400', ':', '- ', '[', '&a', '*a', '~', "'", '#', '\t', '2.9', '0.0']
    mutants = []
    for _ in range(count):
        lines = rng.choice(texts).split('\n')
        for _ in range(rng.randint(1, 3)):
            j = rng.randrange(len(lines))
            cut = rng.randrange(len(lines[j]) + 1)
            edit = rng.randrange(4)
            if edit == 0:
                lines[j] = lines[j][:cut] + rng.choice(tokens) + lines[j][cut + 1:]
            elif edit == 1:
                lines[j] = lines[j][:cut]
            elif edit == 2:
                del lines[j]
            else:
                lines.insert(j, rng.choice(lines))
        mutants.append('\n'.join(lines))
    return mutants


def test_mutated_files_parse_or_are_refused_with_a_line() -> None:
    # Any other exception (a TypeError deep in the parser, a YAML error without a line)
    # would reach a user as a traceback.
    texts = [default_building_path().read_text(encoding='utf-8')] + [
        path.read_text(encoding='utf-8') for path in sorted(BUILDINGS.glob('*.yaml'))]
    parsed = refused = 0
    for text in _mutants(texts, 2000, seed=7):
        try:
            parse_building(text, source='mutant.yaml')
            parsed += 1
        except BuildingError as error:
            assert re.match(r'mutant\.yaml:\d+: ', str(error)), str(error)
            refused += 1
    assert parsed > 100 and refused > 1000  # both ways are exercised
