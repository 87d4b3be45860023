"""
Random buildings for the benchmark of buildings never seen (``scripts/bench.sh buildings``).

:func:`generate` draws one building file: a small grid, partitions grown as connected
regions from random seed cells, doors between neighbouring partitions (a random spanning
tree, so every partition can be reached, plus a few more), robots, survivors and fire in
blocks of their own, and goals as a count (uniform priors: the team knows nothing of where the
survivors are). The text is the building file format of ``docs/team.md``, parsed by
:func:`~hrl_search_core.building.parse_building` before it is returned, so a generated
building meets every check a user's file must (reachability, no robot starting in fire).

Why: every building in ``src/hrl_search_core/test/buildings`` was written by hand, and a
team tuned on a handful of shapes may fail on the next. The generator draws shapes nobody
chose, from a seed, so a run can be repeated and its buildings kept.
"""

from __future__ import annotations

from dataclasses import dataclass
import random

from hrl_search_core.building import BuildingError, parse_building

Cell = tuple[int, int]
"""A grid cell, ``(row, column)``, row 0 at the top."""

_SIDES = ((0, 1), (1, 0), (0, -1), (-1, 0))


@dataclass(frozen=True)
class Shape:
    """The ranges a generated building is drawn from (each bound inclusive)."""

    rows: tuple[int, int] = (2, 4)
    columns: tuple[int, int] = (4, 7)
    partitions: tuple[int, int] = (3, 4)
    blocks_per_partition: tuple[int, int] = (3, 6)
    """A partition's blocks; 6 at most keeps every member MDP under a few million states."""
    robots: int = 4
    survivors: int = 2
    fires: tuple[int, int] = (1, 2)
    extra_door_chance: float = 0.25
    """Chance of a door between two neighbouring partitions beyond the spanning tree's."""
    fire_spread_per_step: float = 0.01

    def __post_init__(self) -> None:
        """
        Check the ranges.

        :raises ValueError: naming the first range that cannot give a building.
        """
        for name in ('rows', 'columns', 'partitions', 'blocks_per_partition', 'fires'):
            low, high = getattr(self, name)
            if not 1 <= low <= high:
                raise ValueError(f'{name} must be a range 1 <= low <= high, got {(low, high)}')
        if self.partitions[0] < 2:
            raise ValueError('a generated building needs at least 2 partitions (doors)')
        if self.robots < 1 or self.survivors < 1:
            raise ValueError('a generated building needs at least one robot and one survivor')
        if self.partitions[0] * self.blocks_per_partition[0] > self.rows[1] * self.columns[1]:
            raise ValueError(f'{self.partitions[0]} partitions of {self.blocks_per_partition[0]} '
                             f'blocks do not fit on a grid of {self.rows[1]} x '
                             f'{self.columns[1]} cells')
        smallest = self.partitions[0] * self.blocks_per_partition[0]
        if self.robots + self.survivors + self.fires[1] > smallest:
            raise ValueError(f'{self.robots} robots, {self.survivors} survivors and up to '
                             f'{self.fires[1]} fires, each in a block of its own, do not fit '
                             f'in {smallest} blocks, the smallest building of this shape')
        if not 0.0 <= self.extra_door_chance <= 1.0:
            raise ValueError('extra_door_chance must be a probability')


MAX_TRIES = 10_000
"""Draws before :func:`generate` gives up (a shape whose ranges rarely fit)."""


def generate(rng: random.Random, name: str, shape: Shape = Shape()) -> str:
    """
    Draw one building file.

    :param rng: the stream the building is drawn from (a seeded ``random.Random``).
    :param name: the building's ``name:``.
    :param shape: the ranges to draw from.
    :return: the file's text, already parsed and checked.
    :raises ValueError: if no valid building was drawn in :data:`MAX_TRIES` draws.
    """
    for _ in range(MAX_TRIES):
        text = _draw(rng, name, shape)
        if text is None:
            continue
        try:
            parse_building(text, f'<generated {name}>')
        except BuildingError:
            continue  # e.g. a block no move reaches (Fig. 3's moves are not symmetric)
        return text
    raise ValueError(f'no building of shape {shape} in {MAX_TRIES} draws; widen its ranges')


def _draw(rng: random.Random, name: str, shape: Shape) -> str | None:
    """Return one candidate file, or None when the draw does not give the shape."""
    n_rows, n_cols = rng.randint(*shape.rows), rng.randint(*shape.columns)
    n_parts = rng.randint(*shape.partitions)
    cells = [(r, c) for r in range(n_rows) for c in range(n_cols)]
    if n_parts * shape.blocks_per_partition[0] > len(cells):
        return None
    owner = _grow(rng, cells, n_parts, shape.blocks_per_partition, (n_rows, n_cols))
    if owner is None:
        return None
    doors = _doors(rng, owner, n_parts, shape.extra_door_chance)
    if doors is None:
        return None
    # Blocks numbered in reading order within each partition (the file's 1..n rule).
    block_of: dict[Cell, tuple[int, int]] = {}
    for j in range(n_parts):
        mine = sorted(cell for cell, o in owner.items() if o == j)
        block_of.update({cell: (j + 1, i) for i, cell in enumerate(mine, 1)})
    blocks = sorted(block_of.values())
    # Survivors apart from the starts (one seen at the start would end the mission at 0 s)
    # and from the fire (the file format refuses neither; the world would burn them).
    picks = rng.sample(blocks, shape.robots + shape.survivors + rng.randint(*shape.fires))
    starts = picks[:shape.robots]
    survivors = picks[shape.robots:shape.robots + shape.survivors]
    fires = picks[shape.robots + shape.survivors:]
    grid = '\n'.join(
        '  ' + ' '.join(f'{block_of[(r, c)][0]}.{block_of[(r, c)][1]}'
                        if (r, c) in block_of else '. ' for c in range(n_cols)).rstrip()
        for r in range(n_rows))
    lines = [f'name: {name}', 'grid: |', grid,
             f'doors: {[[list(block_of[a]), list(block_of[b])] for a, b in doors]}',
             f'goals: {shape.survivors}',
             f'hazards: {[list(b) for b in fires]}',
             f'survivors: {[list(b) for b in survivors]}',
             'robots:']
    lines += [f'  - {{name: member_{i}, start: {list(b)}}}' for i, b in enumerate(starts, 1)]
    lines.append(f'fire_spread_per_step: {shape.fire_spread_per_step}')
    return '\n'.join(lines) + '\n'


def _grow(rng: random.Random, cells: list[Cell], n_parts: int, sizes: tuple[int, int],
          grid: tuple[int, int]) -> dict[Cell, int] | None:
    """Grow ``n_parts`` connected regions, each to a drawn size; None if one stays small."""
    target = [rng.randint(*sizes) for _ in range(n_parts)]
    owner = {cell: j for j, cell in enumerate(rng.sample(cells, n_parts))}
    grown = True
    while grown:
        grown = False
        order = list(range(n_parts))
        rng.shuffle(order)
        for j in order:
            mine = sorted(cell for cell, o in owner.items() if o == j)
            if len(mine) >= target[j]:
                continue
            front = sorted({(r + dr, c + dc) for r, c in mine for dr, dc in _SIDES
                            if 0 <= r + dr < grid[0] and 0 <= c + dc < grid[1]
                            and (r + dr, c + dc) not in owner})
            if front:
                owner[rng.choice(front)] = j
                grown = True
    counts = [sum(o == j for o in owner.values()) for j in range(n_parts)]
    return owner if min(counts) >= sizes[0] else None


def _doors(rng: random.Random, owner: dict[Cell, int], n_parts: int, extra: float
           ) -> list[tuple[Cell, Cell]] | None:
    """Doors between side-by-side cells of two partitions; None if they cannot join all."""
    sides: dict[tuple[int, int], list[tuple[Cell, Cell]]] = {}
    for (r, c), j in sorted(owner.items()):
        for other in ((r, c + 1), (r + 1, c)):
            k = owner.get(other)
            if k is not None and k != j:
                sides.setdefault((min(j, k), max(j, k)), []).append(((r, c), other))
    root = list(range(n_parts))

    def find(j: int) -> int:
        while root[j] != j:
            j = root[j]
        return j

    pairs = sorted(sides)
    rng.shuffle(pairs)
    doors = []
    for j, k in pairs:
        if find(j) != find(k) or rng.random() < extra:
            root[find(j)] = find(k)
            doors.append(rng.choice(sides[(j, k)]))
    return doors if len({find(j) for j in range(n_parts)}) == 1 else None
