"""
Measure the camera classifier's confusion on fresh PyBullet renders: the headless sensor.

For each building and seed a fresh :class:`hrl_search_sim.world.BurningBuildingWorld`
is built (its own layout: light levels, distractors), every block is given one of the
four truth classes in turn (friendly, friendly with a survivor, burning, burning with a
survivor: ``(block index + seed) mod 4``, so the classes are balanced), a robot is placed
in each block and its frame is classified by ``member_node.classifier.classify``. The
counts go to the file :mod:`hrl_search_core.mission.sensor_model` draws from.

    scripts/measure_sensor.sh [--seeds N] [--building FILE ...] [--output FILE]
"""

from __future__ import annotations

import argparse
from collections import Counter
import json
from pathlib import Path
import sys
import time

from hrl_search_core.building import Building, embedded_building_path
from hrl_search_core.mission.sensor_model import CLASSES, CONFIDENCE_STEP
from hrl_search_sim.world import BurningBuildingWorld, WorldParams
from hrl_search_tools.options import building_option
from member_node.classifier import classify

Key = tuple[int, int, float]


def measure(buildings: list[Building], seeds: range) -> dict[str, Counter[Key]]:
    """
    Return, per truth class, the counts of (status, survivor_seen, rounded confidence).

    :param buildings: buildings to render.
    :param seeds: world seeds (layouts) per building.
    """
    counts: dict[str, Counter[Key]] = {name: Counter() for name in CLASSES}
    for building in buildings:
        robot = building.robot_names[0]
        for seed in seeds:
            with BurningBuildingWorld(building, WorldParams(seed=seed)) as world:
                burning = world.model.burning
                for index, block in enumerate(building.blocks):
                    kind = (index + seed) % 4
                    if kind >= 2:
                        world.ignite(block)
                    if kind % 2:
                        world.add_survivor(block)
                for block in building.blocks:
                    truth = world.ground_truth().blocks[block]
                    name = CLASSES[2 * int(block in burning) + int(truth.survivor)]
                    world.place(robot, block)
                    result = classify(world.render(robot))
                    confidence = round(round(result.confidence / CONFIDENCE_STEP)
                                       * CONFIDENCE_STEP, 2)
                    counts[name][(result.status, int(result.survivor_seen), confidence)] += 1
    return counts


def to_table(counts: dict[str, Counter[Key]]) -> dict[str, dict[str, object]]:
    """Return the counts in the file's form: per class, frames and sorted outcomes."""
    return {name: {'frames': sum(c.values()),
                   'outcomes': [[s, v, conf, n] for (s, v, conf), n in sorted(c.items())]}
            for name, c in counts.items()}


def main(args: list[str] | None = None) -> int:
    """Measure and write the confusion file; print a summary per class."""
    parser = argparse.ArgumentParser(
        prog='measure_sensor.sh', description='Render fresh PyBullet frames of every block '
        'of the buildings (fire, survivor, distractors, light as the world draws them), '
        'classify them with the member OpenCV classifier and write the confusion file the '
        'headless missions draw their sensor from.')
    parser.add_argument('--seeds', type=int, default=25, metavar='N',
                        help='world seeds (layouts) per building (default 25)')
    parser.add_argument('--first-seed', type=int, default=0, metavar='S',
                        help='first seed (default 0)')
    parser.add_argument('--building', action='append', default=[], metavar='FILE',
                        help='building YAML (repeatable; default: the embedded paper and large)')
    parser.add_argument('--output', default='', metavar='FILE',
                        help='where to write the JSON (default: print it)')
    options = parser.parse_args(sys.argv[1:] if args is None else args)
    paths = options.building or [str(embedded_building_path(n)) for n in ('paper', 'large')]
    start = time.perf_counter()
    seeds = range(options.first_seed, options.first_seed + options.seeds)
    counts = measure([building_option(parser, p) for p in paths], seeds)
    document = {
        'source': 'scripts/measure_sensor.sh ' + ' '.join(sys.argv[1:] if args is None else args),
        'buildings': [Path(p).name for p in paths], 'seeds': [seeds.start, seeds.stop],
        'classifier': 'member_node.classifier.classify', 'confidence_step': CONFIDENCE_STEP,
        'classes': to_table(counts)}
    text = json.dumps(document, indent=1)
    if options.output:
        Path(options.output).write_text(text + '\n', encoding='utf-8')
    else:
        print(text)
    for name, c in counts.items():
        print(f'{name:>20}: {sum(c.values())} frames', file=sys.stderr)
    print(f'{time.perf_counter() - start:.1f} s', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
