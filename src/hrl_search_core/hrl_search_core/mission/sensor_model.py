"""
A camera classification drawn from the measured confusion of the OpenCV classifier.

The headless missions do not render: a robot's frame of a block is drawn from what the
member node's classifier (``member_node.classifier``) answered on rendered PyBullet
frames of blocks with the same truth. ``scripts/measure_sensor.sh`` renders those frames
(both embedded buildings, many seeds, every block, with and without fire and survivor,
the world's distractors and light levels) and writes the counts to
``hrl_search_core/data/sensor_confusion.json``; a test holds the file against a new
measurement.

The file: for each truth class (``friendly``, ``friendly_survivor``, ``hazardous``,
``hazardous_survivor``), the number of frames and a list of outcomes ``[status,
survivor_seen, confidence, count]``, the confidence rounded to 0.05. Conditions (light,
distractors) are not a key: they are drawn by the world's layout and so are in the
counts as often as a mission meets them.
"""

from __future__ import annotations

from dataclasses import dataclass
import json
from pathlib import Path

from hrl_search_core.member_agent import Frame
import numpy as np
from numpy.typing import NDArray

CLASSES = ('friendly', 'friendly_survivor', 'hazardous', 'hazardous_survivor')
"""Truth classes of a block, index ``2 * burning + survivor``."""
CONFIDENCE_STEP = 0.05
"""Confidences are counted rounded to this step [1]."""
NOISE_FRAME = Frame(status=1, survivor_seen=False, confidence=0.0, quality=0.0)
"""What a broken camera's frame classifies as: unusable (quality near 0)."""


def default_confusion_path() -> Path:
    """Return the confusion file installed with the package."""
    return Path(__file__).resolve().parent.parent / 'data' / 'sensor_confusion.json'


def truth_class(burning: bool, survivor: bool) -> int:
    """Return the index into :data:`CLASSES` of a block's truth."""
    return 2 * int(burning) + int(survivor)


@dataclass(frozen=True)
class _Outcomes:
    cumulative: NDArray[np.float64]
    frames: tuple[Frame, ...]


class SensorModel:
    """
    Draw classified frames of a block from a confusion table.

    :param table: ``{class name: {'frames': n, 'outcomes': [[status, seen, conf, count], ...]}}``.
    :raises ValueError: if a class is missing or has no frames.
    """

    def __init__(self, table: dict[str, dict[str, object]]) -> None:
        """Keep, per truth class, the outcomes and their cumulative probabilities."""
        self.table = table
        self._classes: list[_Outcomes] = []
        for name in CLASSES:
            if name not in table:
                raise ValueError(f'the sensor confusion has no class {name!r}')
            rows = table[name]['outcomes']
            assert isinstance(rows, list)
            counts = np.array([row[3] for row in rows], dtype=np.float64)
            if not counts.sum() > 0:
                raise ValueError(f'the sensor confusion has no frames of class {name!r}')
            frames = tuple(Frame(int(row[0]), bool(row[1]), float(row[2])) for row in rows)
            self._classes.append(_Outcomes(np.cumsum(counts) / counts.sum(), frames))

    @classmethod
    def load(cls, path: Path | None = None) -> SensorModel:
        """Read a confusion file (default: the installed one)."""
        with open(path or default_confusion_path(), encoding='utf-8') as stream:
            return cls(json.load(stream)['classes'])

    def draw(self, burning: bool, survivor: bool, rng: np.random.Generator) -> Frame:
        """
        Draw the classification of one frame of a block with this truth.

        :param burning: the block is on fire.
        :param survivor: a survivor lies in the block.
        :param rng: the mission's sensor stream.
        :return: the frame as the classifier would have classified it.
        """
        outcomes = self._classes[truth_class(burning, survivor)]
        index = int(np.searchsorted(outcomes.cumulative, rng.random(), side='right'))
        return outcomes.frames[min(index, len(outcomes.frames) - 1)]

    def survivor_miss_rate(self, min_confidence: float = 0.5) -> float:
        """
        Return P(a frame acted on misses a survivor in view), by the rule of succession.

        Over the frames of both survivor classes classified at or above ``min_confidence``
        (those a leader and a member act on): ``(misses + 1) / (frames + 2)``, so a
        measurement with no miss still leaves a survivor's block some chance (the leader's
        :class:`~hrl_search_core.goal_belief.GoalBelief`).

        :param min_confidence: the confidence below which frames are ignored [0, 1].
        """
        misses = frames = 0
        for name in ('friendly_survivor', 'hazardous_survivor'):
            rows = self.table[name]['outcomes']
            assert isinstance(rows, list)
            for _, seen, confidence, count in rows:
                if confidence >= min_confidence:
                    frames += count
                    misses += 0 if seen else count
        return (misses + 1) / (frames + 2)

    def rates(self, name: str) -> tuple[float, float, float]:
        """
        Return the rates of one class: status right, survivor right, confident (>= 0.5).

        :param name: one of :data:`CLASSES`.
        """
        burning, survivor = name.startswith('hazardous'), name.endswith('survivor')
        rows = self.table[name]['outcomes']
        assert isinstance(rows, list)
        total = sum(row[3] for row in rows)
        status = sum(row[3] for row in rows if (row[0] == 2) == burning) / total
        seen = sum(row[3] for row in rows if bool(row[1]) == survivor) / total
        sure = sum(row[3] for row in rows if row[2] >= 0.5) / total
        return status, seen, sure
