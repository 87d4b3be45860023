"""
Building model: blocks, partitions, doors and the move rules of the paper's Fig. 3.

A building is read from the YAML file format of ``docs/team.md``; sim, leader and
members all read the same file. Every error names the file, the line and the
problem, and nothing is half-built: :func:`parse_building` either returns a
complete, checked :class:`Building` or raises :class:`BuildingError`.

The file holds two kinds of facts. What the team may know: the grid, the doors,
the robots' start blocks and the goal priors (``goals:``, how many survivors to
find and where each is likely). What only the sim knows: the true ``survivors``,
the initial ``hazards`` and the fire's rate. Leader and members build their
models from the first kind only (:attr:`Building.goal_priors`,
:func:`goal_found_at`, :func:`likely_partition`).

Over 400 lines: most of it is the parser, whose every check names its line.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
import functools
from importlib import resources
from pathlib import Path
import re

from hrl_search_core.vocabulary import Move
import yaml

BlockId = tuple[int, int]
"""A block as ``(partition, block)``, both 1-based, as in the building file."""

ROBOT_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*\Z')
CELL = re.compile(r'(\d+)\.(\d+)\Z')
DEFAULT_FIRE_SPREAD_PER_STEP = 0.01


class BuildingError(ValueError):
    """A building file that cannot be used; the message names the line and the reason."""


@dataclass(frozen=True)
class Robot:
    """One member robot of the building file."""

    name: str
    """Robot name, also its ROS namespace, e.g. ``member_1``."""
    start: BlockId
    """Block the robot starts in."""


@dataclass(frozen=True)
class Building:
    """
    A checked building: the grid, doors, goal priors, initial fire, survivors and robots.

    Blocks are numbered 1..n in each partition (n of its own, at most
    ``blocks_per_partition``), and partitions 1..``n_partitions``; ``cells`` maps each
    block to its grid ``(row, column)``, row 0 at the top (Straight moves to a smaller
    row).
    """

    name: str
    cells: dict[BlockId, tuple[int, int]]
    doors: frozenset[frozenset[BlockId]]
    hazards: tuple[BlockId, ...]
    survivors: tuple[BlockId, ...]
    robots: tuple[Robot, ...]
    fire_spread_per_step: float
    n_partitions: int
    blocks_per_partition: int
    """The largest partition's number of blocks (the paper's x, the length of Bc in eq. 4)."""
    goal_priors: tuple[tuple[float, ...], ...] = ()
    """
    What the team knows of the goals: per goal, P(its survivor is in block b), one
    probability per block of :attr:`blocks` (in that order), summing to 1. One goal per
    survivor to find (the paper's q).
    """

    @property
    def n_goals(self) -> int:
        """Return q, the number of goals (survivors to find) the team knows of."""
        return len(self.goal_priors)

    def goal_prior(self, goal: int, block: BlockId) -> float:
        """
        Return P(goal ``goal``'s survivor is in ``block``), the team's prior.

        :param goal: 0-based goal index.
        :param block: a block of this building.
        :raises KeyError: if the block is not in the building.
        """
        return self.goal_priors[goal][self._block_index[block]]

    def partition_prior(self, goal: int, partition: int) -> float:
        """Return P(goal ``goal``'s survivor is in ``partition``), 1-based partition."""
        return sum(self.goal_priors[goal][i] for i, block in enumerate(self.blocks)
                   if block[0] == partition)

    @functools.cached_property
    def _block_index(self) -> dict[BlockId, int]:
        return {block: i for i, block in enumerate(self.blocks)}

    @property
    def blocks(self) -> list[BlockId]:
        """Every block, sorted by partition then block number."""
        return sorted(self.cells)

    def partition_size(self, partition: int) -> int:
        """Return the number of blocks of ``partition`` (1-based), at most x."""
        return self._sizes[partition - 1]

    @functools.cached_property
    def _sizes(self) -> tuple[int, ...]:
        return tuple(sum(p == j for p, _ in self.cells) for j in range(1, self.n_partitions + 1))

    @property
    def robot_names(self) -> list[str]:
        """Robot names in file order."""
        return [robot.name for robot in self.robots]

    def robot(self, name: str) -> Robot:
        """
        Return the robot called ``name``.

        :raises KeyError: if no robot has that name.
        """
        for robot in self.robots:
            if robot.name == name:
                return robot
        raise KeyError(f'building {self.name!r} has no robot {name!r}; '
                       f'robots: {", ".join(self.robot_names)}')

    @functools.cached_property
    def _block_at(self) -> dict[tuple[int, int], BlockId]:
        return {cell: block for block, cell in self.cells.items()}

    def _cell_owner(self, row: int, col: int) -> BlockId | None:
        return self._block_at.get((row, col))

    def connected(self, a: BlockId, b: BlockId) -> bool:
        """Return True when a robot may pass between the two blocks (same partition or a door)."""
        return a[0] == b[0] or frozenset((a, b)) in self.doors

    def move(self, position: BlockId, action: Move | int) -> BlockId:
        """
        Apply one move rule of Fig. 3 and return the block the robot ends in.

        Left/Right move one column, Straight one row up, Back one row down,
        within a partition or through a door. Where the cell straight up or
        down holds no block the robot may enter, the move goes to that row's
        block of the same partition nearest in column (so Back from 1.5 and 1.6
        reaches 1.7; ties go to the smaller column). A move into a wall or off
        the grid leaves the robot where it is.

        :param position: current block ``(partition, block)``.
        :param action: one of :class:`Move` (1-5).
        :return: the block after the move.
        :raises KeyError: if ``position`` is not a block of this building.
        """
        action = Move(action)
        row, col = self.cells[position]
        if action is Move.STAY:
            return position
        if action in (Move.LEFT, Move.RIGHT):
            target = self._cell_owner(row, col + (1 if action is Move.RIGHT else -1))
            return target if target is not None and self.connected(position, target) else position
        new_row = row - 1 if action is Move.STRAIGHT else row + 1
        target = self._cell_owner(new_row, col)
        if target is not None and self.connected(position, target):
            return target
        same_row = [(abs(c - col), c, block) for block, (r, c) in self.cells.items()
                    if r == new_row and block[0] == position[0]]
        return min(same_row)[2] if same_row else position

    @functools.cached_property
    def _moves(self) -> dict[BlockId, tuple[tuple[Move, BlockId], ...]]:
        """Each block's moves Left, Right, Straight, Back and where they lead."""
        return {block: tuple((move, self.move(block, move))
                             for move in (Move.LEFT, Move.RIGHT, Move.STRAIGHT, Move.BACK))
                for block in self.cells}

    def neighbours(self, position: BlockId) -> list[BlockId]:
        """
        Return the blocks a fire (or a robot) can reach from ``position`` in one move.

        :param position: a block of this building.
        :return: distinct blocks reachable by Left/Right/Straight/Back, sorted.
        """
        reached = {self.move(position, action) for action in Move if action is not Move.STAY}
        reached.discard(position)
        return sorted(reached)


def shortest_paths(building: Building, start: BlockId,
                   avoid: set[BlockId] | frozenset[BlockId] = frozenset(),
                   within: bool = False) -> Iterator[tuple[BlockId, Move, BlockId]]:
    """
    Yield the blocks reachable from ``start``, nearest first (breadth first, Fig. 3's moves).

    Moves are tried Left, Right, Straight, Back, so of several shortest paths the one a
    member takes comes first.

    :param start: the block the paths leave from (not yielded).
    :param avoid: blocks no path enters.
    :param within: True: paths inside ``start``'s partition only.
    :return: ``(block, first move of a shortest path to it, the block before it on that
        path)``.
    """
    first: dict[BlockId, Move] = {start: Move.STAY}
    queue = deque([start])
    while queue:
        here = queue.popleft()
        for move, nxt in building._moves[here]:
            if nxt in first or nxt in avoid or (within and nxt[0] != start[0]):
                continue
            first[nxt] = move if here == start else first[here]
            yield nxt, first[nxt], here
            queue.append(nxt)


def route_into(building: Building, start: BlockId, partition: int,
               avoid: set[BlockId] | frozenset[BlockId] = frozenset()
               ) -> tuple[Move, tuple[BlockId, ...]] | None:
    """
    Return the route a member takes from ``start`` into ``partition``.

    The shortest path to the nearest block of the partition through none of ``avoid``
    (known fire), else (no such path) the shortest path.

    :param partition: the target partition, 1-based.
    :return: (its first move; its blocks after ``start``, ending in the partition's first
        block), or None when ``start`` is in the partition or no path leads there.
    """
    if start[0] != partition:
        for keep_out in ((avoid, frozenset()) if avoid else (frozenset(),)):
            for entered, move, path in _entries(building, start, keep_out):
                if entered == partition:
                    return move, path
    return None


def routes_into(building: Building, start: BlockId,
                avoid: set[BlockId] | frozenset[BlockId] = frozenset()
                ) -> dict[int, tuple[Move, tuple[BlockId, ...]]]:
    """Return :func:`route_into` for every other partition a path reaches, in one search."""
    routes: dict[int, tuple[Move, tuple[BlockId, ...]]] = {}
    for keep_out in ((avoid, frozenset()) if avoid else (frozenset(),)):
        for entered, move, path in _entries(building, start, keep_out):
            routes.setdefault(entered, (move, path))
        if len(routes) == building.n_partitions - 1:
            break
    return routes


def _entries(building: Building, start: BlockId, avoid: set[BlockId] | frozenset[BlockId]
             ) -> Iterator[tuple[int, Move, tuple[BlockId, ...]]]:
    """Yield (partition, first move, path) for each other partition, nearest first."""
    before: dict[BlockId, BlockId] = {}
    entered = {start[0]}
    for block, move, previous in shortest_paths(building, start, avoid):
        before[block] = previous
        if block[0] not in entered:
            entered.add(block[0])
            path = [block]
            while before[path[-1]] != start:
                path.append(before[path[-1]])
            yield block[0], move, tuple(reversed(path))


def goal_found_at(building: Building, block: BlockId,
                  achieved: Sequence[bool | int]) -> int | None:
    """
    Return the goal a survivor found in ``block`` achieves: goals by place.

    The open goal whose prior makes ``block`` most likely; ties go to the lowest
    index. Leader (:class:`~hrl_search_core.team.Team`) and members use this one rule,
    so a survivor achieves the same goal for all of them whatever the order of finds.

    :param building: the building (its goal priors).
    :param block: the block where a survivor was seen.
    :param achieved: per goal, true once achieved; length q.
    :return: the 0-based goal index, or None when every goal is achieved.
    :raises KeyError: if the block is not in the building.
    """
    open_goals = [k for k, done in enumerate(achieved) if not done]
    if not open_goals:
        return None
    return max(open_goals, key=lambda k: (building.goal_prior(k, block), -k))


def likely_partition(building: Building, goal: int) -> int:
    """
    Return the partition (1-based) goal ``goal`` is most likely in, by its prior.

    Where several partitions are equally likely (a uniform prior), goal k takes the
    ``k mod n``-th of the n tied partitions, so the goals of a uniform prior are spread
    over the partitions as the paper's default (goal k in partition ``k mod r + 1``).

    :param building: the building (its goal priors).
    :param goal: 0-based goal index.
    """
    mass = [building.partition_prior(goal, j) for j in range(1, building.n_partitions + 1)]
    best = max(mass)
    tied = [j + 1 for j, m in enumerate(mass) if m >= best - 1e-12]
    return tied[goal % len(tied)]


def default_building_path() -> Path:
    """Return the path of the embedded default building, the paper's Fig. 3 (``paper.yaml``)."""
    return embedded_building_path('paper')


def embedded_building_path(name: str) -> Path:
    """
    Return the path of an embedded building by name (``paper``, ``large``).

    :raises FileNotFoundError: if no embedded building has that name.
    """
    path = Path(str(resources.files('hrl_search_core') / 'buildings' / f'{name}.yaml'))
    if not path.is_file():
        raise FileNotFoundError(f'no embedded building {name!r} (looked for {path})')
    return path


def load_building(path: str | Path | None = None) -> Building:
    """
    Read and check a building file; ``None`` or ``''`` loads the embedded default.

    :raises BuildingError: naming the file, line and reason, if the file is malformed.
    :raises FileNotFoundError: if the file does not exist.
    """
    path = Path(path) if path else default_building_path()
    return parse_building(path.read_text(encoding='utf-8'), source=str(path))


def parse_building(text: str, source: str = '<string>') -> Building:
    """
    Parse and check the text of a building file.

    :param text: YAML text in the format of ``design.md``.
    :param source: file name used in error messages.
    :return: the checked building.
    :raises BuildingError: ``'<source>:<line>: <reason>'`` for the first problem found.
    """
    return _Parser(text, source).parse()


class _Parser:
    """Checks a building file node by node, keeping line numbers for the messages."""

    KEYS = {'name', 'grid', 'doors', 'goals', 'hazards', 'survivors', 'robots',
            'fire_spread_per_step'}
    REQUIRED = ('name', 'grid', 'robots')

    def __init__(self, text: str, source: str) -> None:
        self._text = text
        self._source = source
        self._block_lines: dict[BlockId, int] = {}

    def fail(self, line: int, reason: str) -> BuildingError:
        return BuildingError(f'{self._source}:{line}: {reason}')

    @staticmethod
    def line(node: yaml.Node) -> int:
        return node.start_mark.line + 1

    def parse(self) -> Building:
        try:
            root = yaml.compose(self._text)
        except yaml.YAMLError as exc:
            mark = getattr(exc, 'problem_mark', None)
            line = mark.line + 1 if mark is not None else 1
            raise self.fail(line, f'not valid YAML: {getattr(exc, "problem", exc)}') from None
        if not isinstance(root, yaml.MappingNode):
            raise self.fail(1 if root is None else self.line(root),
                            'a building file must be a YAML mapping with keys '
                            + ', '.join(sorted(self.KEYS)))
        fields: dict[str, yaml.Node] = {}
        for key_node, value_node in root.value:
            key = key_node.value
            if key not in self.KEYS:
                raise self.fail(self.line(key_node), f'unknown key {key!r}; expected one of '
                                f'{", ".join(sorted(self.KEYS))}')
            if key in fields:
                raise self.fail(self.line(key_node), f'key {key!r} given twice')
            fields[key] = value_node
        for key in self.REQUIRED:
            if key not in fields:
                raise self.fail(self.line(root), f'missing required key {key!r}')

        name = self.scalar(fields['name'], 'name')
        cells, n_partitions, per_partition = self.grid(fields['grid'])
        doors = frozenset(
            self.door(node, cells) for node in self.sequence(fields.get('doors'), 'doors'))
        hazards = self.distinct_blocks(fields.get('hazards'), cells, 'hazard')
        survivors = self.distinct_blocks(fields.get('survivors'), cells, 'survivor')
        goal_priors = self.goals(fields.get('goals'), cells, len(survivors))
        robots = self.robots(fields['robots'], cells, hazards)
        spread = DEFAULT_FIRE_SPREAD_PER_STEP
        if 'fire_spread_per_step' in fields:
            spread = self.probability(fields['fire_spread_per_step'], 'fire_spread_per_step')
        building = Building(name=name, cells=cells, doors=doors, hazards=hazards,
                            survivors=survivors, robots=robots, fire_spread_per_step=spread,
                            n_partitions=n_partitions, blocks_per_partition=per_partition,
                            goal_priors=goal_priors)
        self.reachable(building)
        return building

    def reachable(self, building: Building) -> None:
        """Refuse a block a robot cannot reach (a search could never finish), naming its row."""
        for robot in building.robots:  # from each start: a move need not have a move back
            seen, todo = {robot.start}, [robot.start]
            while todo:
                for block in building.neighbours(todo.pop()):
                    if block not in seen:
                        seen.add(block)
                        todo.append(block)
            missing = next((block for block in building.blocks if block not in seen), None)
            if missing is not None:
                raise self.fail(self._block_lines[missing],
                                f'block {missing[0]}.{missing[1]} cannot be reached from '
                                f'{robot.start[0]}.{robot.start[1]}, where {robot.name} starts: '
                                'no move or door leads there')

    def scalar(self, node: yaml.Node, what: str) -> str:
        if not isinstance(node, yaml.ScalarNode) or node.value == '':
            raise self.fail(self.line(node), f'{what} must be a non-empty text')
        return str(node.value)

    def sequence(self, node: yaml.Node | None, what: str) -> list[yaml.Node]:
        if node is None or (isinstance(node, yaml.ScalarNode) and node.tag.endswith(':null')):
            return []
        if not isinstance(node, yaml.SequenceNode):
            raise self.fail(self.line(node), f'{what} must be a list')
        return list(node.value)

    def integer(self, node: yaml.Node, what: str) -> int:
        if not isinstance(node, yaml.ScalarNode) or not re.fullmatch(r'\d+', node.value):
            got = f', got {node.value!r}' if isinstance(node, yaml.ScalarNode) else ''
            raise self.fail(self.line(node), f'{what} must be a positive integer{got}')
        return int(node.value)

    def probability(self, node: yaml.Node, what: str) -> float:
        try:
            value = float(self.scalar(node, what))
        except ValueError:
            raise self.fail(self.line(node), f'{what} must be a number in [0, 1]') from None
        if not 0.0 <= value <= 1.0:
            raise self.fail(self.line(node), f'{what} must be in [0, 1], got {value}')
        return value

    def grid(self, node: yaml.Node) -> tuple[dict[BlockId, tuple[int, int]], int, int]:
        if not isinstance(node, yaml.ScalarNode) or node.tag.endswith(':null'):
            raise self.fail(self.line(node), 'grid must be a literal block (grid: |) of rows')
        # A literal block's text starts on the line after the '|'.
        first_line = self.line(node) + (1 if node.style in ('|', '>') else 0)
        cells: dict[BlockId, tuple[int, int]] = {}
        lines: dict[BlockId, int] = {}
        rows = node.value.split('\n')
        for row, text in enumerate(rows):
            for col, token in enumerate(text.split()):
                if token == '.':
                    continue
                match = CELL.fullmatch(token)
                if match is None:
                    raise self.fail(first_line + row, f'grid cell {token!r} is neither P.B '
                                    '(partition.block) nor "."')
                block = (int(match[1]), int(match[2]))
                if block[0] < 1 or block[1] < 1:
                    raise self.fail(first_line + row,
                                    f'grid cell {token!r}: partitions and blocks are 1-based')
                if block in cells:
                    raise self.fail(first_line + row, f'block {token} appears twice in the grid')
                cells[block] = (row, col)
                lines[block] = first_line + row
        if not cells:
            raise self.fail(self.line(node), 'grid has no blocks')
        self._block_lines = lines
        partitions = sorted({p for p, _ in cells})
        if partitions != list(range(1, len(partitions) + 1)):
            # the line of the first block of the first partition past a gap
            past = min(p for i, p in enumerate(partitions) if p != i + 1)
            raise self.fail(lines[(past, min(b for q, b in cells if q == past))],
                            f'partitions must be numbered 1..r without gaps, got {partitions}')
        counts = {p: sorted(b for q, b in cells if q == p) for p in partitions}
        for p, numbers in counts.items():
            # the line of the partition's first block out of place
            if numbers != list(range(1, len(numbers) + 1)):
                wrong = min(b for i, b in enumerate(numbers) if b != i + 1)
                raise self.fail(lines[(p, wrong)], f'blocks of partition {p} must be numbered '
                                f'1..n without gaps, got {numbers}')
        # Partitions may differ in size: the member MDP's Bc has one digit per block of the
        # largest, and a smaller partition's digits past its own blocks are padding
        # (member.model.MemberModel).
        return cells, len(partitions), max(len(numbers) for numbers in counts.values())

    def block(self, node: yaml.Node, cells: dict[BlockId, tuple[int, int]], what: str) -> BlockId:
        items = self.sequence(node, what)
        if len(items) != 2:
            raise self.fail(self.line(node), f'{what} must be [partition, block]')
        block = (self.integer(items[0], f'{what} partition'),
                 self.integer(items[1], f'{what} block'))
        if block not in cells:
            raise self.fail(self.line(node), f'{what} [{block[0]}, {block[1]}] is not a block '
                            'of the grid')
        return block

    def distinct_blocks(self, node: yaml.Node | None, cells: dict[BlockId, tuple[int, int]],
                        what: str) -> tuple[BlockId, ...]:
        """
        Read a list of blocks, each listed once.

        A block twice is refused: two survivors in one block would count as two to find while
        a find in a block achieves one goal (goals by place), so the mission could never end
        with all found; a hazard twice would start one fire twice.
        """
        blocks: list[BlockId] = []
        for item in self.sequence(node, f'{what}s'):
            block = self.block(item, cells, what)
            if block in blocks:
                raise self.fail(self.line(item), f'{what} [{block[0]}, {block[1]}] is listed '
                                f'twice; one {what} per block')
            blocks.append(block)
        return tuple(blocks)

    def door(self, node: yaml.Node, cells: dict[BlockId, tuple[int, int]]) -> frozenset[BlockId]:
        ends = self.sequence(node, 'door')
        if len(ends) != 2:
            raise self.fail(self.line(node),
                            'a door must be [[partition, block], [partition, block]]')
        a, b = (self.block(end, cells, 'door end') for end in ends)
        if a[0] == b[0]:
            raise self.fail(self.line(node), f'door {list(a)}-{list(b)} joins a partition to '
                            'itself; doors join two partitions')
        (ra, ca), (rb, cb) = cells[a], cells[b]
        if abs(ra - rb) + abs(ca - cb) != 1:
            raise self.fail(self.line(node), f'door {list(a)}-{list(b)} joins blocks that are '
                            'not side by side in the grid')
        return frozenset((a, b))

    def goals(self, node: yaml.Node | None, cells: dict[BlockId, tuple[int, int]],
              n_survivors: int) -> tuple[tuple[float, ...], ...]:
        """
        Read ``goals:``, the team's knowledge of the survivors, as one prior per goal.

        ``goals: N`` is N goals, each uniform over every block; a list gives one entry per
        goal: ``any`` (uniform), or a mapping with ``partitions: [j, ...]`` and/or
        ``blocks: [[p, b], ...]``, uniform over the blocks they name. Without ``goals:``
        the team is told how many survivors there are and nothing of where (uniform).
        """
        blocks = sorted(cells)
        uniform = tuple(1.0 / len(blocks) for _ in blocks)
        if node is None:
            return (uniform,) * n_survivors
        if isinstance(node, yaml.ScalarNode) and not node.tag.endswith(':null'):
            entries: list[yaml.Node | None] = [None] * self.integer(node, 'goals')
        else:
            entries = list(self.sequence(node, 'goals'))
        if n_survivors and len(entries) != n_survivors:
            raise self.fail(self.line(node), f'goals names {len(entries)} goals and survivors '
                            f'lists {n_survivors}; the team must know how many to find')
        priors = []
        for entry in entries:
            if entry is None or (isinstance(entry, yaml.ScalarNode) and entry.value == 'any'):
                priors.append(uniform)
                continue
            if not isinstance(entry, yaml.MappingNode):
                raise self.fail(self.line(entry), 'a goal must be any, {partitions: [j, ...]} '
                                'or {blocks: [[p, b], ...]}')
            likely: set[BlockId] = set()
            for key_node, value in entry.value:
                if key_node.value == 'partitions':
                    for item in self.sequence(value, 'goal partitions'):
                        j = self.integer(item, 'goal partition')
                        if not any(b[0] == j for b in blocks):
                            raise self.fail(self.line(item), f'goal partition {j} is not a '
                                            'partition of the grid')
                        likely.update(b for b in blocks if b[0] == j)
                elif key_node.value == 'blocks':
                    likely.update(self.block(item, cells, 'goal block')
                                  for item in self.sequence(value, 'goal blocks'))
                else:
                    raise self.fail(self.line(key_node), f'unknown goal key '
                                    f'{key_node.value!r}; expected partitions or blocks')
            if not likely:
                raise self.fail(self.line(entry), 'a goal must name at least one partition or '
                                'block (or be any)')
            priors.append(tuple(1.0 / len(likely) if b in likely else 0.0 for b in blocks))
        return tuple(priors)

    def robots(self, node: yaml.Node, cells: dict[BlockId, tuple[int, int]],
               hazards: tuple[BlockId, ...] = ()) -> tuple[Robot, ...]:
        robots: list[Robot] = []
        for item in self.sequence(node, 'robots'):
            if not isinstance(item, yaml.MappingNode):
                raise self.fail(self.line(item), 'a robot must be {name: ..., start: [p, b]}')
            fields = {key.value: value for key, value in item.value}
            unknown = set(fields) - {'name', 'start'}
            if unknown or 'name' not in fields or 'start' not in fields:
                raise self.fail(self.line(item),
                                'a robot must have exactly the keys name and start')
            name = self.scalar(fields['name'], 'robot name')
            if not ROBOT_NAME.match(name):
                raise self.fail(self.line(fields['name']), f'robot name {name!r} is not a valid '
                                'ROS name (letter, then letters, digits or _)')
            if any(robot.name == name for robot in robots):
                raise self.fail(self.line(fields['name']), f'two robots are named {name!r}')
            start = self.block(fields['start'], cells, 'robot start')
            if start in hazards:
                raise self.fail(self.line(fields['start']), f'robot {name} starts in block '
                                f'{start[0]}.{start[1]}, which burns at the start (hazards); '
                                'start it in a block that is not on fire')
            robots.append(Robot(name, start))
        if not robots:
            raise self.fail(self.line(node), 'robots must list at least one robot')
        return tuple(robots)
