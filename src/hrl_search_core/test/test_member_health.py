"""A member's self-diagnosis: sensor faults, camera silence and low fuel."""

import math

from hrl_search_core.member_health import HealthConfig, HealthMonitor
from hrl_search_core.vocabulary import Fault, Health
import pytest

CONFIG = HealthConfig(low_fuel_threshold=0.1, bad_frames_for_fault=3, camera_timeout_s=5.0)


def test_healthy_robot_reports_ok_and_its_energy() -> None:
    monitor = HealthMonitor(CONFIG)
    assert monitor.report(0.0).health is Health.OK
    assert math.isnan(monitor.report(0.0).energy)
    monitor.battery(0.5)
    assert monitor.frame(1.0, quality=1.0)
    report = monitor.report(1.5)
    assert (report.health, report.fault, report.energy) == (Health.OK, Fault.NONE, 0.5)


def test_unusable_frames_in_a_row_make_a_lasting_sensor_fault() -> None:
    monitor = HealthMonitor(CONFIG)
    assert not monitor.frame(1.0, quality=0.1)
    assert not monitor.frame(1.5, quality=0.1)
    assert monitor.frame(2.0, quality=0.9)  # a good frame resets the count
    for t in (2.5, 3.0, 3.5):
        monitor.frame(t, quality=0.0)
    assert monitor.faulty
    monitor.frame(4.0, quality=1.0)
    assert monitor.report(4.0).fault is Fault.SENSOR


def test_the_default_diagnosis_faults_at_the_second_noise_frame_and_never_on_good_ones() -> None:
    monitor = HealthMonitor(HealthConfig())
    for t in range(100):
        assert monitor.frame(0.5 * t, quality=1.0)
    assert not monitor.frame(50.0, quality=0.02)
    assert monitor.report(50.2).health is Health.OK  # one bad frame is not yet a fault
    assert not monitor.frame(50.5, quality=0.02)
    assert monitor.report(50.7).fault is Fault.SENSOR


def test_camera_silence_counts_from_the_first_valid_time() -> None:
    monitor = HealthMonitor(CONFIG)
    assert monitor.report(100.0).health is Health.OK  # clock just became valid
    assert monitor.report(104.9).health is Health.OK
    report = monitor.report(105.0)
    assert (report.health, report.fault) == (Health.FAULT, Fault.OTHER)
    monitor.frame(106.0, quality=1.0)
    assert monitor.report(106.5).health is Health.OK


def test_low_fuel_at_the_threshold() -> None:
    monitor = HealthMonitor(CONFIG)
    monitor.battery(0.1)
    assert monitor.report(0.0).health is Health.LOW_FUEL


@pytest.mark.parametrize('field, value', [('low_fuel_threshold', 1.5),
                                          ('bad_frames_for_fault', 0),
                                          ('camera_timeout_s', 0.0)])
def test_bad_config_is_refused(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        HealthConfig(**{field: value})
