"""
Camera-frame classifier of the member robots: pure OpenCV and numpy, no ROS.

:func:`classify` takes one RGB frame (any size) and says whether the block it
shows is FRIENDLY or HAZARDOUS (on fire), whether a survivor is in view, and
how sure it is. The rules are colour *and* structure, because colour alone is
fooled by what the sim puts in friendly blocks (orange boxes, red drums,
yellow crates, smoke without flame, dim and bright light):

1. **Exposure normalisation.** The frame is scaled so its median luma is
   mid-grey (gain clipped to [0.5, 4]). Hue and saturation do not change
   under a uniform gain, so dim and bright rooms give the same colour masks;
   the brightness rules below are relative to the normalised frame.
2. **Fire = bright flame cores wrapped in flame colours.** A flame is
   brightest at its core: pale yellow (hue 17-35 deg/2, moderate saturation,
   high value), surrounded by saturated orange and red, on a glowing patch.
   A core pixel counts only if the ring just outside its blob is mostly
   saturated warm colour (hue <= 26 or >= 170, saturation >= 140). Then:

   * an orange box or red drum is uniform and saturated: it has no pale core,
     however much orange it shows;
   * a yellow crate is too saturated for a core, and a lit face of a box that
     clips toward yellow in bright light has floor, not flame, around it;
   * skin in bright light can reach core hue, but is ringed by vest and floor;
   * smoke is grey (low saturation) and adds nothing, so a smoky room with no
     flame stays FRIENDLY, as the issue asks.

   The fire score is the area of ringed cores plus a small share of the
   warm area touching them (the glow), as a fraction of the frame.
3. **Survivor = a high-visibility lime vest.** Survivors in the world wear a
   lime-green vest (hue 38-68 deg/2, saturation >= 150) with silver bands;
   nothing else in the building is that colour (fire, boxes and crates are
   hue <= 35 even when bright light clips them toward yellow). A survivor is
   seen when the lime area is a large enough fraction of the frame.
4. **Confidence.** Each decision's confidence grows with the distance of its
   score from the threshold (a logistic in log-score), and the frame's
   quality scales both: a black frame (median luma < 8) or a noise frame
   (mean neighbour difference > 35 grey levels, far above rendered or
   photographed scenes) gives confidence near 0, so a member can ignore it.
5. **Familiarity.** The rules above were made for camera views of the sim's
   building, and say nothing useful about other pictures; a frame unlike those
   gets a low confidence, whatever it shows. Two measures, after exposure
   normalisation: *structure*, the grey-level spread left after fitting a plane
   to the frame (0 for a flat, white or solid-colour frame, about 0.4 for a
   linear gradient: its quantisation; at least 0.84 over 420 rendered frames of
   both buildings, 40 seeds, dim to bright light), and *edge density*, the share
   of pixels with a Sobel gradient above 40 (at most 0.13 on those frames; a
   top-down map diagram of the building with its grid lines and labels has
   about 0.21). The confidence is multiplied by a ramp of each: 0 below 0.5 and
   1 above 0.8 of structure, 1 below 0.15 and 0 above 0.2 of edge density.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import cv2
from hrl_search_core.vocabulary import BlockStatus
import numpy as np
from numpy.typing import NDArray

FIRE_THRESHOLD = 0.002
"""Fire score (fraction of the frame) above which a frame is HAZARDOUS."""
SURVIVOR_THRESHOLD = 0.004
"""Lime-vest area (fraction of the frame) above which a survivor is seen."""
REFERENCE_AREA = 160 * 120
"""Frame area the morphology radii are tuned for [px]; other sizes scale them."""
STRUCTURE_RAMP = (0.5, 0.8)
"""Residual grey spread after a plane fit [levels]: unfamiliar below, familiar above."""
EDGE_RAMP = (0.15, 0.20)
"""Share of strong-edge pixels: familiar below, unfamiliar (a diagram) above."""
EDGE_MAGNITUDE = 40.0
"""Sobel gradient magnitude of an edge pixel [grey levels]."""


@dataclass(frozen=True)
class Classification:
    """What one camera frame shows."""

    status: BlockStatus
    """FRIENDLY or HAZARDOUS."""
    survivor_seen: bool
    """True when a survivor is in view."""
    confidence: float
    """Confidence of the whole classification (status and survivor) [0, 1]."""
    fire_score: float = 0.0
    """Flame-core evidence, fraction of the frame; above FIRE_THRESHOLD means fire [1]."""
    survivor_score: float = 0.0
    """Lime-vest area, fraction of the frame; above SURVIVOR_THRESHOLD means a survivor [1]."""
    quality: float = 1.0
    """Frame quality: 1 for a normal frame, near 0 for black or noise frames [0, 1]."""
    familiarity: float = 1.0
    """How much the frame looks like what the classifier was made for (a view of the
    sim's building): 1 for such a frame, 0 for a flat, gradient or diagram picture [0, 1]."""

    @property
    def hazardous(self) -> bool:
        """Return True when the status is HAZARDOUS."""
        return self.status is BlockStatus.HAZARDOUS


def classify(rgb: NDArray[np.uint8]) -> Classification:
    """
    Classify one RGB frame: block status, survivor in view, confidence.

    :param rgb: image, shape (H, W, 3), RGB channel order, dtype uint8 (any H, W >= 8).
    :return: the classification; see the module docstring for the rules.
    :raises ValueError: if the array is not an (H, W, 3) uint8 image.
    """
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f'expected an (H, W, 3) uint8 RGB image, got shape {rgb.shape} '
                         f'dtype {rgb.dtype}')
    if rgb.shape[0] < 8 or rgb.shape[1] < 8:
        raise ValueError(f'image too small to classify: {rgb.shape[1]}x{rgb.shape[0]} px')
    quality = frame_quality(rgb)
    normalised = normalise_exposure(rgb)
    familiar = familiarity(normalised)
    hsv = cv2.cvtColor(normalised, cv2.COLOR_RGB2HSV)
    # Brightness for the flame cores: the larger of the normalised and the raw
    # value, because normalising a brightly lit room darkens its flames too.
    hsv[:, :, 2] = np.maximum(hsv[:, :, 2], rgb.max(axis=2))
    fire = fire_score(hsv)
    survivor = survivor_score(hsv)
    hazardous = fire > FIRE_THRESHOLD
    seen = survivor > SURVIVOR_THRESHOLD
    confidence = quality * familiar * min(_margin_confidence(fire, FIRE_THRESHOLD),
                                          _margin_confidence(survivor, SURVIVOR_THRESHOLD))
    return Classification(
        status=BlockStatus.HAZARDOUS if hazardous else BlockStatus.FRIENDLY, survivor_seen=seen,
        confidence=float(np.clip(confidence, 0.0, 1.0)), fire_score=fire,
        survivor_score=survivor, quality=quality, familiarity=familiar)


def familiarity(normalised: NDArray[np.uint8]) -> float:
    """
    Rate how much an exposure-normalised frame looks like a view of the sim's building.

    :param normalised: image, shape (H, W, 3), uint8, after :func:`normalise_exposure`.
    :return: the product of the structure and edge-density ramps (module docstring, 5).
    """
    gray = cv2.cvtColor(normalised, cv2.COLOR_RGB2GRAY).astype(np.float32)
    height, width = gray.shape
    rows, cols = np.mgrid[0:height, 0:width]
    design = np.stack([np.ones(gray.size), cols.ravel(), rows.ravel()], axis=1)
    plane, *_ = np.linalg.lstsq(design, gray.ravel().astype(np.float64), rcond=None)
    structure = float((gray.ravel() - design @ plane).std())
    magnitude = np.hypot(cv2.Sobel(gray, cv2.CV_32F, 1, 0), cv2.Sobel(gray, cv2.CV_32F, 0, 1))
    edges = float((magnitude > EDGE_MAGNITUDE).mean())
    return _ramp(structure, *STRUCTURE_RAMP) * (1.0 - _ramp(edges, *EDGE_RAMP))


def _ramp(value: float, low: float, high: float) -> float:
    """Return 0 at or below ``low``, 1 at or above ``high``, linear between."""
    return float(np.clip((value - low) / (high - low), 0.0, 1.0))


def normalise_exposure(rgb: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """
    Scale a frame so its median luma is 128 (gain clipped to [0.5, 4]).

    :param rgb: image, shape (H, W, 3), uint8.
    :return: the scaled image, same shape, uint8 (saturating at 255).
    """
    luma = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    median = float(np.median(luma))
    gain = float(np.clip(128.0 / max(median, 1.0), 0.5, 4.0))
    return cv2.convertScaleAbs(rgb, alpha=gain)


def frame_quality(rgb: NDArray[np.uint8]) -> float:
    """
    Rate how usable a frame is: near 0 for black or pure-noise frames, 1 for a scene.

    :param rgb: image, shape (H, W, 3), uint8.
    :return: quality in [0.02, 1].
    """
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY).astype(np.int16)
    median = float(np.median(gray))
    dark = float(np.clip((median - 4.0) / 12.0, 0.0, 1.0))
    roughness = 0.5 * (float(np.abs(np.diff(gray, axis=0)).mean())
                       + float(np.abs(np.diff(gray, axis=1)).mean()))
    smooth = float(np.clip((45.0 - roughness) / 20.0, 0.0, 1.0))
    return max(0.02, dark * smooth)


def _scale(hsv: NDArray[np.uint8]) -> float:
    return math.sqrt(hsv.shape[0] * hsv.shape[1] / REFERENCE_AREA)


def _masks(hsv: NDArray[np.uint8]) -> tuple[NDArray[np.uint8], NDArray[np.uint8]]:
    """Return (warm, core) masks (0/255) of a normalised HSV frame."""
    h, s, v = hsv[:, :, 0], hsv[:, :, 1], hsv[:, :, 2]
    warm = ((h <= 26) | (h >= 170)) & (s >= 140) & (v >= 50)
    core = (h >= 17) & (h <= 35) & (s >= 40) & (s <= 200) & (v >= 200)
    return warm.astype(np.uint8) * 255, core.astype(np.uint8) * 255


def fire_score(hsv: NDArray[np.uint8]) -> float:
    """
    Return the flame evidence of a normalised HSV frame, as a fraction of its area.

    Flame cores (pale, bright, yellow) count when the ring just outside each
    core blob is at least half saturated warm colour; the warm region touching
    ringed cores (the flames' body and glow) adds a tenth of its area.

    :param hsv: OpenCV HSV image (H in 0..179), shape (H, W, 3), uint8.
    :return: score >= 0; compare with FIRE_THRESHOLD.
    """
    warm, core = _masks(hsv)
    if not core.any():
        return 0.0
    radius = max(1, round(2 * _scale(hsv)))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    count, labels, stats, _ = cv2.connectedComponentsWithStats(core, connectivity=8)
    ringed = np.zeros(core.shape, dtype=np.uint8)
    for label in range(1, count):
        x, y, w, h, area = stats[label]
        x0, y0 = max(0, x - radius - 1), max(0, y - radius - 1)
        x1 = min(core.shape[1], x + w + radius + 1)
        y1 = min(core.shape[0], y + h + radius + 1)
        blob = (labels[y0:y1, x0:x1] == label).astype(np.uint8)
        ring = cv2.dilate(blob, kernel) & ~blob.astype(bool)
        ring_size = int(ring.sum())
        if ring_size == 0:
            continue
        warm_share = float(np.count_nonzero(warm[y0:y1, x0:x1][ring.astype(bool)])) / ring_size
        if warm_share >= 0.5:
            ringed[y0:y1, x0:x1][blob.astype(bool)] = 255
    core_area = int(np.count_nonzero(ringed))
    if core_area == 0:
        return 0.0
    grown = cv2.dilate(ringed, kernel, iterations=2)
    _, warm_labels = cv2.connectedComponents(warm, connectivity=8)
    touching = np.unique(warm_labels[(grown > 0) & (warm > 0)])
    touching = touching[touching > 0]
    body_area = int(np.isin(warm_labels, touching).sum()) if touching.size else 0
    return (core_area + 0.1 * body_area) / float(core.size)


def survivor_score(hsv: NDArray[np.uint8]) -> float:
    """
    Return the high-visibility lime area of a normalised HSV frame, as a fraction of its area.

    Only blobs of at least a few pixels count, so speckle (noise, JPEG
    artefacts) does not add up to a survivor.

    :param hsv: OpenCV HSV image (H in 0..179), shape (H, W, 3), uint8.
    :return: score in [0, 1]; compare with SURVIVOR_THRESHOLD.
    """
    h, s, v = hsv[:, :, 0], hsv[:, :, 1], hsv[:, :, 2]
    lime = ((h >= 38) & (h <= 68) & (s >= 150) & (v >= 70)).astype(np.uint8)
    if not lime.any():
        return 0.0
    lime = cv2.morphologyEx(lime, cv2.MORPH_OPEN, np.ones((2, 2), np.uint8))
    count, _, stats, _ = cv2.connectedComponentsWithStats(lime, connectivity=8)
    min_blob = max(4, round(12 * _scale(hsv) ** 2))
    area = int(sum(stats[i, cv2.CC_STAT_AREA] for i in range(1, count)
                   if stats[i, cv2.CC_STAT_AREA] >= min_blob))
    return area / float(lime.size)


def _margin_confidence(score: float, threshold: float) -> float:
    """Map a score's distance from its threshold (in log space) to a confidence in [0.5, 1)."""
    margin = abs(math.log((score + 0.05 * threshold) / threshold))
    return 1.0 / (1.0 + math.exp(-2.0 * margin)) if margin < 30 else 1.0
