"""
A member robot's self-diagnosis: what it reports as health and fault in its heartbeat.

Pure and clock-free (every method takes sim time in seconds). The member node feeds it
camera frames and battery readings; the heartbeat carries what :meth:`HealthMonitor.report`
returns. A robot reports (paper section 1, "Error Detection"):

- a sensor fault after ``bad_frames_for_fault`` unusable frames in a row (black or noise:
  the classifier's frame quality is low);
- a fault when no frame has arrived for ``camera_timeout_s`` (the robot's camera or
  computer hangs);
- low fuel when its charge is at or below ``low_fuel_threshold``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from hrl_search_core.vocabulary import Fault, Health


@dataclass(frozen=True)
class HealthConfig:
    """Thresholds of a member's self-diagnosis."""

    low_fuel_threshold: float = 0.1
    """Charge at or below which the robot reports low fuel [0, 1]."""
    bad_frames_for_fault: int = 2
    """Unusable frames in a row that make a sensor fault. Two, for a prompt diagnosis: frames
    come every 0.5 s of sim time while the robot stands, and a fault is reported at the next
    heartbeat; the second frame confirms the first (one torn or dark frame is no fault). A
    normal frame never falls near the threshold: every one of 384 renders of both buildings
    (12 seeds, fire and survivors) has quality 1.0; a noise or black frame has 0.02."""
    camera_timeout_s: float = 15.0
    """No frame for this long is a fault [s, sim time]."""
    min_frame_quality: float = 0.5
    """Frames below this quality (classifier's frame_quality) are unusable [0, 1]."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.low_fuel_threshold <= 1.0:
            raise ValueError(f'low_fuel_threshold must be in [0, 1], got '
                             f'{self.low_fuel_threshold}')
        if self.bad_frames_for_fault < 1:
            raise ValueError(f'bad_frames_for_fault must be >= 1, got {self.bad_frames_for_fault}')
        if not self.camera_timeout_s > 0.0:
            raise ValueError(f'camera_timeout_s must be > 0, got {self.camera_timeout_s}')
        if not 0.0 <= self.min_frame_quality <= 1.0:
            raise ValueError(f'min_frame_quality must be in [0, 1], got '
                             f'{self.min_frame_quality}')


@dataclass(frozen=True)
class HealthReport:
    """What a heartbeat says about the robot."""

    health: Health
    fault: Fault
    energy: float
    """Charge [0, 1]; NaN until the battery has been read."""
    detail: str


class HealthMonitor:
    """Track frames and battery; say whether the robot is OK, low on fuel or faulty."""

    def __init__(self, config: HealthConfig) -> None:
        """Start healthy; the camera watchdog counts from the first report or frame."""
        self.config = config
        self._last_frame_s: float | None = None
        self._bad_frames = 0
        self._sensor_fault = False
        self.energy = math.nan

    def frame(self, now_s: float, quality: float) -> bool:
        """
        Record a camera frame; return True if it is usable.

        :param now_s: sim time of the frame [s].
        :param quality: the classifier's frame quality [0, 1].
        """
        self.camera_alive(now_s)
        usable = quality >= self.config.min_frame_quality
        self._bad_frames = 0 if usable else self._bad_frames + 1
        if self._bad_frames >= self.config.bad_frames_for_fault:
            self._sensor_fault = True
        return usable

    def camera_alive(self, now_s: float) -> None:
        """
        Record that a frame arrived, classified or not: the camera watchdog's input.

        :param now_s: sim time of the frame [s].
        """
        self._last_frame_s = max(self._last_frame_s or now_s, now_s)

    def battery(self, energy: float) -> None:
        """Record a battery reading, a fraction of full charge [0, 1]."""
        self.energy = float(energy)

    def report(self, now_s: float) -> HealthReport:
        """Return the robot's health at ``now_s`` [s] (faults stay until restart)."""
        if self._sensor_fault:
            return HealthReport(Health.FAULT, Fault.SENSOR, self.energy,
                                f'{self.config.bad_frames_for_fault} unusable frames in a row')
        if self._last_frame_s is None:
            # The clock may only now be valid (sim time starts at 0 until /clock arrives).
            self._last_frame_s = now_s
        silent = now_s - self._last_frame_s
        if silent >= self.config.camera_timeout_s:
            return HealthReport(Health.FAULT, Fault.OTHER, self.energy,
                                f'no camera frame for {silent:.1f} s')
        if self.energy <= self.config.low_fuel_threshold:
            return HealthReport(Health.LOW_FUEL, Fault.NONE, self.energy,
                                f'charge {self.energy:.0%}')
        return HealthReport(Health.OK, Fault.NONE, self.energy, 'ok')

    @property
    def faulty(self) -> bool:
        """Return True once a sensor fault has been diagnosed (the paper's f = 1)."""
        return self._sensor_fault
