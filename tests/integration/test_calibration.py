"""The model's calibration check: the bundled real log vs a simulated runway takeoff, phase by
phase (``scripts/compare_real_log.py`` prints and plots the same comparison)."""

from __future__ import annotations

import dataclasses
from typing import Any

import pytest

from fwland.sim.airframes import F16_LOG_VIBRATION
from fwland.study.calibration import compare_runway_takeoff, fit_vibration, log_phases
from tests.helpers import real_log

pytest.importorskip("pyulog")
pytestmark = pytest.mark.jsbsim


@pytest.fixture(scope="module")
def comparison() -> dict[tuple[str, str], dict[str, Any]]:
    rows, _trace = compare_runway_takeoff(real_log(), seed=0)
    return {(str(r["phase"]), str(r["measure"])): r for r in rows}


def test_the_airframes_vibration_numbers_are_the_fit_to_the_log() -> None:
    fitted = fit_vibration(log_phases(real_log()))
    for f in dataclasses.fields(F16_LOG_VIBRATION):
        assert getattr(F16_LOG_VIBRATION, f.name) == pytest.approx(
            getattr(fitted, f.name), rel=0.05
        ), f.name


def test_the_log_phases_are_what_the_log_shows() -> None:
    s = log_phases(real_log())
    assert s.t_liftoff_s == pytest.approx(55.5, abs=0.2)  # climb starts: 15 m/s, -vz > 1 m/s


@pytest.mark.parametrize(
    ("phase", "measure", "lo", "hi"),
    [
        # raw vibration (after the sensor's 30 Hz low-pass) on the ground: the calibrated model
        ("rest", "horizontal_m_s2", 0.5, 2.0),
        ("taxi", "horizontal_m_s2", 0.8, 1.25),
        ("taxi", "vertical_m_s2", 0.8, 1.25),
        ("roll", "horizontal_m_s2", 0.8, 1.25),
        ("roll", "vertical_m_s2", 0.8, 1.25),
        ("taxi", "gyro_rad_s", 0.7, 1.4),
        ("roll", "gyro_rad_s", 0.7, 1.4),
        # the motor standing: the simulated ramp passes 14 % throttle at 21 % on average
        ("motor_standing", "horizontal_m_s2", 0.7, 2.0),
        # what the detector's F_acc makes of it (px4-1.11 filters, as the log's firmware)
        ("taxi", "f_acc_median_m_s2", 0.7, 1.6),
        ("roll", "f_acc_median_m_s2", 0.7, 1.6),
        ("roll", "f_acc_p95_m_s2", 0.7, 1.4),
        # the motor in the air above 5 Hz, at 78 % throttle in the sim vs 43 % in the log
        ("air", "horizontal_fast_m_s2", 1.0, 2.5),
        # the MS4525DO-class airspeed at rest through PX4's chain
        ("rest", "airspeed_sd_m_s", 0.8, 1.25),
    ],
)
def test_simulated_phase_matches_the_log(
    comparison: dict[tuple[str, str], dict[str, Any]],
    phase: str,
    measure: str,
    lo: float,
    hi: float,
) -> None:
    r = comparison[(phase, measure)]
    assert lo <= float(r["sim_over_log"]) <= hi, r


def test_known_differences_stay_what_the_note_says(
    comparison: dict[tuple[str, str], dict[str, Any]],
) -> None:
    # in the air the log's F-16 manoeuvres (its 1 s high-pass keeps the climb-out's 1-5 Hz
    # content) while the simulated aerosonde climbs straight: the sim reads less there
    assert comparison[("air", "horizontal_m_s2")]["sim_over_log"] < 1.0
    # the velocity estimate's default noise (0.1 m/s per axis, GNSS-grade) is above this
    # log's very quiet 0.02 m/s at rest; irrelevant at LNDFW_VEL_XY_MAX = 5 m/s
    assert 1.0 < comparison[("rest", "groundspeed_sd_m_s")]["sim_over_log"] < 6.0
