"""The simulated estimator attitude (fwland.sensing.attitude) and what px4-main makes of it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fwland.core.params import make_params
from fwland.core.trace import RunKey
from fwland.detector.reference import run_reference
from fwland.sensing.attitude import (
    TILT_BIAS_DEG,
    TILT_WANDER_DEG,
    euler_to_quaternion,
    simulate_attitude,
)
from fwland.sensing.config import SensorConfig
from fwland.sensing.cycles import build_detector_inputs
from fwland.sensing.sensors import G_M_S2
from tests.helpers import rest_trace

SENSOR = SensorConfig()


def tilted_rest(roll_deg: float, pitch_deg: float, draw: int = 0) -> object:
    """At rest, roll and pitch fixed: the specific force is R^T (0, 0, -g)."""
    tr = rest_trace(30.0, key=RunKey("synthetic", "synthetic", 0, draw))
    r, p = math.radians(roll_deg), math.radians(pitch_deg)
    n = tr.n
    return tr.replace(
        roll_rad=np.full(n, r),
        pitch_rad=np.full(n, p),
        yaw_rad=np.full(n, 1.0),
        f_x_m_s2=np.full(n, G_M_S2 * math.sin(p)),
        f_y_m_s2=np.full(n, -G_M_S2 * math.sin(r) * math.cos(p)),
        f_z_m_s2=np.full(n, -G_M_S2 * math.cos(r) * math.cos(p)),
    )


def test_euler_to_quaternion_is_body_to_ned() -> None:
    """Pitch up 90 deg: body x (nose) points up, i.e. NED (0, 0, -1)."""
    q = euler_to_quaternion(np.array([0.0]), np.array([math.pi / 2]), np.array([0.0]))[:, 0]
    w, x, y, z = q
    nose_down = 2 * (x * z - w * y)  # third row, first column of R(q)
    assert nose_down == pytest.approx(-1.0) and np.linalg.norm(q) == pytest.approx(1.0)


def test_the_estimate_is_the_truth_plus_a_small_seeded_error() -> None:
    errors = []
    for draw in range(200):
        tr = tilted_rest(10.0, 20.0, draw)
        att = simulate_attitude(tr, seed=1)
        assert att.received.all()
        np.testing.assert_allclose(np.linalg.norm(att.q, axis=0), 1.0, atol=1e-12)
        w, x, y, z = att.q
        pitch = np.degrees(np.arcsin(np.clip(-2 * (x * z - w * y), -1, 1)))
        errors.append(pitch - 20.0)
    e = np.array(errors)
    per_run = e.mean(axis=1)
    expected = math.hypot(TILT_BIAS_DEG, TILT_WANDER_DEG)
    assert np.std(e[:, 0]) == pytest.approx(expected, rel=0.25)
    assert np.abs(e).max() < 6 * expected and np.std(per_run) > 0.1
    again = simulate_attitude(tilted_rest(10.0, 20.0, 3), seed=1).q
    np.testing.assert_array_equal(again, simulate_attitude(tilted_rest(10.0, 20.0, 3), seed=1).q)


@pytest.mark.parametrize(("roll", "pitch"), [(0.0, 15.0), (25.0, 8.0)])
def test_px4_main_reads_a_tilted_vehicle_at_rest_as_near_zero_px4_1_18_as_g_sin_tilt(
    roll: float, pitch: float
) -> None:
    for draw in range(5):
        tr = tilted_rest(roll, pitch, draw)
        body_xy = math.hypot(tr.f_x_m_s2[0], tr.f_y_m_s2[0])
        for profile, expected, tol in (("px4-1.18", 0.9 * body_xy, 0.15), ("px4-main", 0.0, 0.3)):
            di = build_detector_inputs(
                tr, sensor=SENSOR, airspeed_path="px4", profile=profile, seed=2
            )
            f_acc = run_reference(di, make_params(profile)).f_accel_m_s2[200:]
            assert np.abs(f_acc - expected).max() < tol, (profile, draw)


def test_the_attitude_stream_leaves_every_other_input_unchanged() -> None:
    """A new stream: the IMU, velocity and airspeed columns are those of the same run before
    the attitude existed (each noise has its own stream)."""
    tr = tilted_rest(5.0, 5.0, 1)
    di = build_detector_inputs(
        tr, sensor=SENSOR, airspeed_path="kalman", profile="px4-1.18", seed=4
    )
    other = dataclasses.replace(tr, roll_rad=tr.roll_rad + 0.1)  # only the attitude changes
    dj = build_detector_inputs(
        other, sensor=SENSOR, airspeed_path="kalman", profile="px4-1.18", seed=4
    )
    for name in ("ax_m_s2", "ay_m_s2", "vx_m_s", "airspeed_m_s", "wx_rad_s"):
        np.testing.assert_array_equal(getattr(di, name), getattr(dj, name), err_msg=name)
    assert not np.array_equal(di.q1, dj.q1)
