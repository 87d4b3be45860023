"""Building files: the move rules of Fig. 3, and refusal of malformed files with the line."""

from hrl_search_core.building import (
    BuildingError, default_building_path, embedded_building_path, load_building, Move,
    parse_building)
import pytest

PAPER = load_building()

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
    (MINIMAL.replace('.   .   2.2', 'x.1 .   2.2'), 4, "grid cell 'x.1'"),
    (MINIMAL.replace('.   .   2.2', '.   .   .'), 2, 'partition 2 has 1 blocks'),
    (MINIMAL.replace('name: tiny', 'name: tiny\ncolour: red'), 2, "unknown key 'colour'"),
    (MINIMAL.replace('[[[1, 2], [2, 1]]]', '[[[1, 1], [2, 2]]]'), 5, 'not side by side'),
    ('name: x\ngrid: [\n', 3, 'not valid YAML'),
])
def test_malformed_files_name_line_and_reason(text: str, line: int, reason: str) -> None:
    with pytest.raises(BuildingError, match=f'^bad.yaml:{line}: .*{reason}'):
        parse_building(text, source='bad.yaml')


def test_missing_robots_key() -> None:
    with pytest.raises(BuildingError, match="missing required key 'robots'"):
        parse_building('name: x\ngrid: |\n  1.1\n', source='bad.yaml')
