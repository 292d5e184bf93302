"""IMU vibration: the model's law, what reaches the low-passed IMU, the online copy the
simulator's launch detector uses, and the launch input of the detector cycles (no JSBSim)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fwland.core.trace import Vibration
from fwland.sensing.config import SensorConfig
from fwland.sensing.cycles import build_detector_inputs
from fwland.sensing.sensors import OnlineImu, estimator_accel_norm, simulate_imu
from fwland.sensing.vibration import (
    highpass_rms_m_s2,
    moving_average,
    vibration_rms_m_s2,
    vibration_rms_sample_m_s2,
)
from fwland.sim.airframes import F16_LOG_VIBRATION
from tests.helpers import rest_trace, throw_trace

QUIET = SensorConfig(accel_noise_m_s2=0.0, accel_bias_m_s2=0.0, gyro_noise_rad_s=0.0)


def test_the_law_motor_and_ground_in_quadrature() -> None:
    v = F16_LOG_VIBRATION
    thr = np.array([0.0, 0.14, 1.0, 0.0, 0.5])
    gs = np.array([0.0, 0.0, 0.0, 20.0, 20.0])
    ground = np.array([True, True, True, True, False])
    h, z = vibration_rms_m_s2(v, thr, gs, ground)
    assert h[0] == 0.0 and z[0] == 0.0
    assert h[1] == pytest.approx(v.motor_m_s2 * 0.14**v.motor_exponent)
    assert h[2] == pytest.approx(v.motor_m_s2)
    assert h[3] == pytest.approx(v.ground_horizontal_m_s2, rel=1e-4)  # saturated at speed
    assert z[3] == pytest.approx(v.ground_vertical_m_s2, rel=1e-4)
    assert h[4] == pytest.approx(v.motor_m_s2 * 0.5**v.motor_exponent)  # in the air: motor only
    for i in range(thr.size):
        assert vibration_rms_sample_m_s2(v, thr[i], gs[i], bool(ground[i])) == pytest.approx(
            (h[i], z[i]), rel=1e-12
        )
    assert vibration_rms_sample_m_s2(None, 1.0, 5.0, True) == (0.0, 0.0)


def test_the_imu_shows_the_vibration_after_its_low_pass() -> None:
    tr = rest_trace(60.0, rate_hz=200.0).replace(throttle_cmd=np.full(12001, 1.0))
    vib = dataclasses.replace(F16_LOG_VIBRATION, motor_m_s2=1.5)
    imu = simulate_imu(tr.replace(vibration=vib), QUIET, seed=2)
    h = highpass_rms_m_s2(imu.t_s, imu.f_x_m_s2, imu.f_y_m_s2)
    assert h == pytest.approx(1.5, rel=0.05)
    assert highpass_rms_m_s2(imu.t_s, imu.f_z_m_s2) == pytest.approx(1.5, rel=0.05)
    gyro = highpass_rms_m_s2(imu.t_s, imu.p_rad_s, imu.q_rad_s, imu.r_rad_s)
    assert gyro == pytest.approx(vib.gyro_rad_s_per_m_s2 * 1.5 * math.sqrt(2), rel=0.05)
    still = simulate_imu(tr, QUIET, seed=2)  # no vibration model: none
    assert highpass_rms_m_s2(still.t_s, still.f_x_m_s2, still.f_y_m_s2) < 1e-9


def test_the_online_imu_equals_the_sensor_stage() -> None:
    tr = throw_trace(t_throw_s=2.0, duration_s=4.0).replace(
        throttle_cmd=np.linspace(0.0, 1.0, 801), vibration=F16_LOG_VIBRATION
    )
    sensor = SensorConfig()
    imu = simulate_imu(tr, sensor, seed=5)
    online = OnlineImu(5, tr.key, 2 * tr.n, sensor, tr.vibration, 200.0)  # more draws: same
    gs = tr.groundspeed_m_s
    for i in range(tr.n):
        f = (float(tr.f_x_m_s2[i]), float(tr.f_y_m_s2[i]), float(tr.f_z_m_s2[i]))
        online.push(f, float(tr.throttle_cmd[i]), float(gs[i]), bool(tr.on_ground[i]))
        if i % 37 == 0 or i == tr.n - 1:
            got = online.filtered()
            want = (imu.f_x_m_s2[i], imu.f_y_m_s2[i], imu.f_z_m_s2[i])
            assert got == pytest.approx(want, abs=1e-9)


def test_the_estimator_acceleration_is_zero_at_rest_and_the_stroke_in_a_throw() -> None:
    rest = rest_trace(10.0, rate_hz=200.0)
    acc = estimator_accel_norm(rest, simulate_imu(rest, QUIET, seed=0))
    assert np.abs(acc).max() < 1e-3
    tr = throw_trace(t_throw_s=2.0, stroke_s=0.3, v_end_m_s=12.0, duration_s=4.0)
    acc = estimator_accel_norm(tr, simulate_imu(tr, QUIET, seed=0))
    assert acc.max() == pytest.approx(np.abs(tr.a_north_m_s2).max(), rel=0.05)


def test_launch_waiting_ends_when_the_noisy_stroke_passes_the_threshold_at_50_hz() -> None:
    # a 0.3 s raised-cosine stroke to 12 m/s peaks at 80 m/s^2: above 30 for ~0.2 s
    tr = throw_trace(t_throw_s=2.0, stroke_s=0.3, v_end_m_s=12.0, duration_s=4.0)
    tr = dataclasses.replace(tr, launch_detection_on=True, held=tr.t_s < 2.3)
    inp = build_detector_inputs(
        tr, sensor=SensorConfig(), airspeed_path="px4", profile="px4-1.18", seed=1
    )
    waiting = np.asarray(inp.launch_waiting)
    t_end = float(inp.t_s[np.argmax(~waiting)])
    imu = simulate_imu(tr, SensorConfig(), seed=1)
    acc = estimator_accel_norm(tr, imu)
    t50 = tr.t_s[::4]  # the mode manager's 50 Hz
    above = acc[::4] > 30.0
    k = int(np.argmax(above))
    assert above[k : k + 3].all()
    assert t_end == pytest.approx(t50[k + 2], abs=1e-9)  # the third 0.02 s sample exceeds 0.05
    assert waiting[inp.t_s < t50[k + 2]].all()


def test_the_measure_is_a_centred_one_second_high_pass() -> None:
    t = np.arange(0, 20, 0.005)
    slow = 3.0 * np.sin(2 * np.pi * 0.1 * t)  # manoeuvre-like, removed
    fast = 0.5 * np.sin(2 * np.pi * 20.0 * t)
    assert highpass_rms_m_s2(t, slow + fast) == pytest.approx(0.5 / math.sqrt(2), rel=0.1)
    assert highpass_rms_m_s2(t, slow) < 0.1 * 3.0 / math.sqrt(2)
    assert moving_average(np.arange(5.0), 3) == pytest.approx([1.0, 1.0, 2.0, 3.0, 3.0])
    assert math.isnan(highpass_rms_m_s2(t, fast, mask=np.zeros(t.size, bool)))


def test_vibration_facts_are_positive() -> None:
    for f in dataclasses.fields(Vibration):
        assert getattr(F16_LOG_VIBRATION, f.name) > 0
