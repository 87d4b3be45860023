"""
Tests of the camera classifier on real PyBullet frames of the burning-building world.

The accuracy test renders every block of both embedded buildings for many
seeds, with random extra fire, the world's own distractors (orange boxes, red
drums, yellow crates, smoke without flame) and light levels from dim to
bright, and scores the classifier against the world's ground truth.
"""

from collections.abc import Iterator
from pathlib import Path

import cv2
from hrl_search_core.building import Building, embedded_building_path, load_building
from hrl_search_core.vocabulary import BlockStatus
from hrl_search_sim.world import BurningBuildingWorld, Distractor, SensorFault, WorldParams
from member_node.classifier import Classification, classify
from member_node.classify_cli import main
import numpy as np
import pytest

FRIENDLY_BLOCK = (1, 1)
"""A block of the paper building with no fire and no survivor at the start."""


def _sample(seeds: range) -> list[tuple[str, tuple, bool, bool, Classification]]:
    """Classify every block of every seed's world; return (building, block, truth, result)."""
    rows = []
    for seed in seeds:
        building = load_building(embedded_building_path('paper' if seed % 2 else 'large'))
        rng = np.random.default_rng(seed + 1000)
        params = WorldParams(seed=seed, distractor_density=0.5, light_range=(0.3, 1.6),
                             fire_light=0.6)
        with BurningBuildingWorld(building, params) as world:
            for block in building.blocks:
                if rng.random() < 0.3:
                    world.ignite(block)
            truth = world.ground_truth()
            robot = building.robots[0].name
            for block in building.blocks:
                world.place(robot, block)
                rows.append((building.name, block, truth.blocks[block].burning,
                             truth.blocks[block].survivor, classify(world.render(robot))))
    return rows


@pytest.fixture(scope='module')
def sample() -> list[tuple[str, tuple, bool, bool, Classification]]:
    return _sample(range(40))


def test_status_accuracy_on_world_frames(sample: list) -> None:
    correct = sum(burning == result.hazardous for _, _, burning, _, result in sample)
    accuracy = correct / len(sample)
    wrong = [(name, block) for name, block, burning, _, result in sample
             if burning != result.hazardous]
    assert accuracy >= 0.98, f'status accuracy {accuracy:.3f} over {len(sample)}; wrong: {wrong}'
    assert sum(burning for _, _, burning, _, _ in sample) > 0.2 * len(sample)


def test_survivor_accuracy_on_world_frames(sample: list) -> None:
    correct = sum(survivor == result.survivor_seen for _, _, _, survivor, result in sample)
    accuracy = correct / len(sample)
    assert accuracy >= 0.98, f'survivor accuracy {accuracy:.3f} over {len(sample)}'
    assert sum(survivor for _, _, _, survivor, _ in sample) > 0.1 * len(sample)


def test_confident_on_world_frames(sample: list) -> None:
    assert min(result.confidence for *_, result in sample) > 0.8


@pytest.fixture
def bare() -> Iterator[tuple[Building, BurningBuildingWorld]]:
    """Build the paper building with no random distractors and normal light everywhere."""
    building = load_building()
    with BurningBuildingWorld(building, WorldParams(seed=4, distractor_density=0.0)) as world:
        for block in building.blocks:
            world.set_light(block, 1.0)
        world.place('member_1', FRIENDLY_BLOCK)
        yield building, world


def _naive_fire(rgb: np.ndarray) -> bool:
    """Apply the naive rule the distractors are there to defeat: lots of orange/red pixels."""
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    warm = ((hsv[..., 0] <= 25) | (hsv[..., 0] >= 170)) & (hsv[..., 1] >= 120)
    return bool(warm.mean() > 0.01)


@pytest.mark.parametrize('kind', [Distractor.ORANGE_BOX, Distractor.RED_DRUM,
                                  Distractor.YELLOW_CRATE])
@pytest.mark.parametrize('light', [0.35, 1.0, 1.6])
def test_coloured_objects_in_friendly_block_are_friendly(
        bare: tuple[Building, BurningBuildingWorld], kind: Distractor, light: float) -> None:
    _, world = bare
    world.add_distractor(FRIENDLY_BLOCK, kind)
    world.set_light(FRIENDLY_BLOCK, light)
    frame = world.render('member_1')
    result = classify(frame)
    assert result.status is BlockStatus.FRIENDLY, result
    assert not result.survivor_seen
    assert result.confidence > 0.8
    if kind is not Distractor.YELLOW_CRATE:
        assert _naive_fire(frame), 'the distractor should fool a naive colour rule'


def test_orange_box_and_drum_together_are_friendly(
        bare: tuple[Building, BurningBuildingWorld]) -> None:
    _, world = bare
    for kind in Distractor:
        world.add_distractor(FRIENDLY_BLOCK, kind)
    assert classify(world.render('member_1')).status is BlockStatus.FRIENDLY


@pytest.mark.parametrize('light', [0.35, 1.0, 1.6])
def test_smoke_without_flame_is_friendly(
        bare: tuple[Building, BurningBuildingWorld], light: float) -> None:
    _, world = bare
    world.add_distractor(FRIENDLY_BLOCK, Distractor.SMOKE)
    world.set_light(FRIENDLY_BLOCK, light)
    assert world.ground_truth().blocks[FRIENDLY_BLOCK].smoke
    assert classify(world.render('member_1')).status is BlockStatus.FRIENDLY


@pytest.mark.parametrize('light', [1.0, 1.6])
def test_fire_is_hazardous(bare: tuple[Building, BurningBuildingWorld], light: float) -> None:
    _, world = bare
    world.ignite(FRIENDLY_BLOCK)
    world.set_light(FRIENDLY_BLOCK, light)
    result = classify(world.render('member_1'))
    assert result.status is BlockStatus.HAZARDOUS
    assert result.hazardous and result.confidence > 0.8


def test_fire_in_dim_light_is_hazardous() -> None:
    building = load_building()
    params = WorldParams(seed=6, distractor_density=0.0, fire_light=0.35)
    with BurningBuildingWorld(building, params) as world:
        world.ignite(FRIENDLY_BLOCK)
        world.set_light(FRIENDLY_BLOCK, 0.35)
        world.place('member_1', FRIENDLY_BLOCK)
        assert classify(world.render('member_1')).status is BlockStatus.HAZARDOUS


def test_fire_with_distractors_and_survivor(bare: tuple[Building, BurningBuildingWorld]) -> None:
    _, world = bare
    for kind in Distractor:
        world.add_distractor((1, 6), kind)
    world.ignite((1, 6))
    world.place('member_1', (1, 6))
    result = classify(world.render('member_1'))
    assert result.status is BlockStatus.HAZARDOUS
    assert result.survivor_seen


@pytest.mark.parametrize('light', [0.35, 1.0, 1.6])
def test_survivor_seen_in_any_light(bare: tuple[Building, BurningBuildingWorld],
                                    light: float) -> None:
    _, world = bare
    world.set_light((2, 4), light)
    world.place('member_1', (2, 4))
    result = classify(world.render('member_1'))
    assert result.survivor_seen and result.status is BlockStatus.FRIENDLY


def test_any_image_size(bare: tuple[Building, BurningBuildingWorld]) -> None:
    _, world = bare
    world.ignite((1, 6))
    world.place('member_1', (1, 6))
    frame = world.render('member_1')
    for size in ((80, 60), (320, 240), (640, 480)):
        result = classify(cv2.resize(frame, size, interpolation=cv2.INTER_LINEAR))
        assert result.hazardous and result.survivor_seen, size


@pytest.mark.parametrize('fault', [SensorFault.NOISE, SensorFault.BLACK])
def test_sensor_fault_frames_have_low_confidence(
        bare: tuple[Building, BurningBuildingWorld], fault: SensorFault) -> None:
    _, world = bare
    world.sensor_fault('member_1', fault)
    assert classify(world.render('member_1')).confidence < 0.1


def test_rejects_non_images() -> None:
    with pytest.raises(ValueError):
        classify(np.zeros((10, 10), dtype=np.uint8))
    with pytest.raises(ValueError):
        classify(np.zeros((10, 10, 3), dtype=np.float32))


def test_cli_classifies_png_and_jpeg_and_reports_bad_files(
        bare: tuple[Building, BurningBuildingWorld], tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    _, world = bare
    world.ignite(FRIENDLY_BLOCK)
    fire = tmp_path / 'fire.png'
    cv2.imwrite(str(fire), cv2.cvtColor(world.render('member_1'), cv2.COLOR_RGB2BGR))
    world.place('member_1', (2, 4))
    survivor = tmp_path / 'survivor.jpg'
    cv2.imwrite(str(survivor), cv2.cvtColor(world.render('member_1'), cv2.COLOR_RGB2BGR),
                [cv2.IMWRITE_JPEG_QUALITY, 90])
    junk = tmp_path / 'notes.txt'
    junk.write_text('not an image')
    code = main([str(fire), str(junk), str(survivor), str(tmp_path / 'missing.png')])
    out, err = capsys.readouterr()
    assert code == 1
    lines = out.splitlines()
    assert len(lines) == 2
    assert lines[0].startswith(f'{fire}  hazardous  survivor=no  confidence=')
    assert lines[1].startswith(f'{survivor}  friendly  survivor=yes  confidence=')
    assert str(junk) in err and 'missing.png' in err


def test_cli_all_good_exits_zero(bare: tuple[Building, BurningBuildingWorld], tmp_path: Path,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    _, world = bare
    frame = tmp_path / 'frame.png'
    cv2.imwrite(str(frame), cv2.cvtColor(world.render('member_1'), cv2.COLOR_RGB2BGR))
    assert main([str(frame)]) == 0
    assert 'friendly  survivor=no' in capsys.readouterr().out


def test_cli_help(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(['--help'])
    assert exit_info.value.code == 0
    assert 'IMAGE' in capsys.readouterr().out


def _map_diagram() -> np.ndarray:
    """
    Return a top-down map diagram of the paper building, 160 x 120, as a mission map draws it.

    White paper, one square per block (green friendly, red burning, grey unknown) with a
    black outline and its label, the robots as blue dots and a lime star (the vest colour)
    where a survivor was found: the picture the issue saw called "survivor=yes".
    """
    building = load_building()
    image = np.full((120, 160, 3), 255, np.uint8)
    size = 22
    colours = [(60, 180, 75), (220, 40, 30), (150, 150, 150)]
    for index, (block, (row, col)) in enumerate(sorted(building.cells.items())):
        x, y = 8 + col * (size + 4), 8 + row * (size + 4)
        cv2.rectangle(image, (x, y), (x + size, y + size), colours[index % 3], -1)
        cv2.rectangle(image, (x, y), (x + size, y + size), (0, 0, 0), 1)
        cv2.putText(image, f'{block[0]}.{block[1]}', (x + 2, y + 14),
                    cv2.FONT_HERSHEY_PLAIN, 0.7, (0, 0, 0), 1)
        if index % 4 == 1:
            cv2.circle(image, (x + size - 5, y + size - 5), 3, (30, 60, 220), -1)
    star = np.array([[130, 70], [134, 82], [146, 82], [136, 89], [140, 101],
                     [130, 94], [120, 101], [124, 89], [114, 82], [126, 82]], np.int32)
    cv2.fillPoly(image, [star], (150, 230, 20))
    cv2.polylines(image, [star], True, (0, 0, 0), 1)
    return image


UNLIKE = {
    'grey': lambda: np.full((120, 160, 3), 128, np.uint8),
    'white': lambda: np.full((120, 160, 3), 255, np.uint8),
    'orange': lambda: np.tile(np.array([255, 140, 0], np.uint8), (120, 160, 1)),
    'gradient': lambda: np.repeat(np.repeat(
        np.linspace(0, 255, 160).astype(np.uint8)[None, :, None], 120, 0), 3, 2),
    'map diagram': _map_diagram,
}


@pytest.mark.parametrize('name', sorted(UNLIKE))
def test_frames_unlike_the_building_get_low_confidence(name: str) -> None:
    result = classify(UNLIKE[name]())
    assert result.confidence < 0.2 and result.familiarity < 0.2, (name, result)


def test_world_frames_are_familiar(sample: list) -> None:
    assert min(result.familiarity for *_, result in sample) == 1.0


USER_DETECTOR = """
from hrl_search_core.vocabulary import BlockStatus
from member_node.classifier import Classification


class EverythingBurns:
    def classify(self, rgb):
        return Classification(BlockStatus.HAZARDOUS, False, 0.7)
"""


def test_the_classifier_is_a_plug_in(bare: tuple[Building, BurningBuildingWorld],
                                     tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from member_node.perception import (
        check_classification, ClassifierError, DEFAULT, load_classifier)
    _, world = bare
    frame = world.render('member_1')
    assert load_classifier(DEFAULT).classify(frame) == classify(frame)
    assert load_classifier('member_node.perception:OpenCvClassifier').classify(
        frame) == classify(frame)
    # A user's own detector, in a module of their own.
    (tmp_path / 'my_detector.py').write_text(USER_DETECTOR)
    monkeypatch.syspath_prepend(str(tmp_path))
    result = load_classifier('my_detector:EverythingBurns').classify(frame)
    assert result.hazardous and result.confidence == 0.7
    for bad in ('no_such_module:Thing', 'member_node.classifier:missing', 'nonsense',
                'member_node.classifier:classify'):  # a function, not a classifier
        with pytest.raises(ClassifierError):
            load_classifier(bad)
    for wrong in (Classification(BlockStatus.FRIENDLY, False, 1.5),
                  Classification(BlockStatus.FRIENDLY, False, float('nan')), 'friendly'):
        with pytest.raises(ValueError):
            check_classification(wrong)
