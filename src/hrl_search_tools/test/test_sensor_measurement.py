"""The headless sensor model's file against a fresh (small) measurement of the classifier."""

import math

from hrl_search_core.building import load_building
from hrl_search_core.mission.sensor_model import CLASSES, SensorModel
from hrl_search_tools.measure_sensor import measure, to_table
import numpy as np


def test_confusion_file_matches_a_new_measurement() -> None:
    # Seeds the file's measurement did not use (it used 0..24): a fresh sample.
    fresh = SensorModel(to_table(measure([load_building()], range(100, 106))))
    recorded = SensorModel.load()
    for name in CLASSES:
        frames = fresh.table[name]['frames']
        assert isinstance(frames, int) and frames >= 15, name
        for what, new, old in zip(('status', 'survivor', 'confident'),
                                  fresh.rates(name), recorded.rates(name)):
            # Three binomial standard errors of the small sample, at least 0.1.
            tolerance = max(0.1, 3 * math.sqrt(max(old * (1 - old), 0.01) / frames))
            assert abs(new - old) <= tolerance, f'{name} {what}: {new:.3f} vs file {old:.3f}'


def test_draws_follow_the_table() -> None:
    table = {name: {'frames': 4, 'outcomes': [[1, 0, 0.9, 3], [2, 1, 0.4, 1]]}
             for name in CLASSES}
    model = SensorModel(table)
    rng = np.random.default_rng(0)
    frames = [model.draw(False, False, rng) for _ in range(4000)]
    share = sum(f.status == 2 for f in frames) / len(frames)
    assert abs(share - 0.25) < 0.03
    assert {(f.status, f.survivor_seen, f.confidence) for f in frames} == {
        (1, False, 0.9), (2, True, 0.4)}
