"""Launch detection (SPEC 4): float32 counter, reset, motor delay, activation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwland.core.params import make_params
from fwland.detector.launch import (
    FLYING,
    LAUNCH_DETECTED_DISABLED_MOTOR,
    launch_states,
    launch_waiting,
    push_detected_s,
)

T = np.arange(100) / 100.0
ON = make_params(overrides={"FW_LAUN_DETCN_ON": 1})


def accel(*spans: tuple[int, int]) -> np.ndarray:
    a = np.zeros(T.size)
    for k0, k1 in spans:
        a[k0:k1] = 40.0  # above FW_LAUN_AC_THLD 30 m/s^2
    return a


def test_float32_counter_needs_six_samples_at_100_hz() -> None:
    assert np.float32(0.01) * 5 <= np.float32(0.05)  # the reason (SPEC 4)
    five = launch_waiting(T, accel((10, 15)), np.ones(T.size, bool), ON)
    assert five.all()
    six = launch_waiting(T, accel((10, 16)), np.ones(T.size, bool), ON)
    assert six[:15].all() and not six[15:].any()


def test_a_sample_at_or_below_threshold_resets_the_counter() -> None:
    a = accel((10, 13), (14, 17))
    a[13] = 30.0  # equal to the threshold: not above
    assert launch_waiting(T, a, np.ones(T.size, bool), ON).all()


def test_motor_delay_state_then_flying() -> None:
    ps = ON.with_values({"FW_LAUN_MOT_DEL": 0.1})
    states = launch_states(T, accel((10, 16)), np.ones(T.size, bool), ps)
    assert states[15] == LAUNCH_DETECTED_DISABLED_MOTOR
    assert states[-1] == FLYING
    assert not launch_waiting(T, accel((10, 16)), np.ones(T.size, bool), ps)[15:].any()


def test_off_by_default_and_reset_when_inactive() -> None:
    active = np.ones(T.size, bool)
    assert not launch_waiting(T, accel(), active, make_params()).any()
    active[50:60] = False
    w = launch_waiting(T, accel((10, 16)), active, ON)
    assert not w[15:50].any() and not w[50:60].any() and w[60:].all()


def test_dt_is_clamped_to_50_ms() -> None:
    slow = np.arange(10) * 0.2  # 5 Hz: each dt clamps to 0.05 s, 2 samples exceed 0.05
    a = np.full(10, 40.0)
    w = launch_waiting(slow, a, np.ones(10, bool), ON)
    assert w[0] and not w[1:].any()


def test_first_sample_has_the_upper_dt_clamp() -> None:
    """Deviation note: PX4's first position-control call sees a huge interval -> 0.05 s."""
    a = accel((0, 2))
    w = launch_waiting(T, a, np.ones(T.size, bool), ON)
    assert w[0] and not w[1:].any()  # 0.05 (not > 0.05), then 0.06 > 0.05


@pytest.mark.parametrize(
    ("accel_m_s2", "n_samples", "ac_t_s"),
    [
        (40.0, 30, 0.05),  # the simulated hand launch: PX4's default FW_LAUN_AC_T
        (30.5, 6, 0.05),  # just above the threshold, just long enough
        (40.0, 5, 0.05),  # too short: 5 x 0.01f is not above 0.05f
        (30.0, 30, 0.05),  # at the threshold: never
        (40.0, 60, 0.2),
        (40.0, 60, 0.33),
    ],
)
def test_the_closed_form_of_one_push_agrees_with_the_sampled_detector(
    accel_m_s2: float, n_samples: int, ac_t_s: float
) -> None:
    """``push_detected_s`` (what the simulator starts its motor with) against ``launch_states``
    on the push sampled at 100 Hz: the same sample at the default FW_LAUN_AC_T, at most one
    sample apart otherwise, and never detected exactly when the closed form says never."""
    params = make_params(overrides={"FW_LAUN_DETCN_ON": 1, "FW_LAUN_AC_T": ac_t_s})
    t = np.arange(200) / 100.0
    a = np.zeros(t.size)
    a[10 : 10 + n_samples] = accel_m_s2
    states = launch_states(t, a, np.ones(t.size, bool), params)
    closed = push_detected_s(accel_m_s2, n_samples / 100.0, params)
    detected = np.flatnonzero(states != 0)
    if math.isinf(closed):
        assert detected.size == 0
        return
    sampled = t[detected[0]] - t[10]
    tolerance = 1e-9 if ac_t_s == 0.05 else 0.01 + 1e-9
    assert abs(sampled - closed) <= tolerance
