"""Commander auto-disarm (docs/autodisarm-and-launch.md) and PX4's Hysteresis (docs/detector.md),
narrative tests."""

from __future__ import annotations

import numpy as np
import pytest

from fwland.detector.commander import AutoDisarm, disarm_landed_array, takeoffs
from fwland.detector.hysteresis import (
    Hysteresis,
    hysteresis_reference,
    rise_delayed,
    seconds_to_us,
    seconds_to_us_array,
)
from tests.helpers import cycles, run, step


def flight(n: int, fly_from: int, fly_to: int, **cols: object) -> object:
    """Armed on the ground, flying (airspeed 15 m/s) on [fly_from, fly_to), then at rest."""
    air = np.zeros(n)
    air[fly_from:fly_to] = 15.0
    return cycles(n, airspeed_m_s=air, **cols)


def test_hysteresis_follows_px4_rules() -> None:
    h = Hysteresis(False, time_from_true_us=0, time_from_false_us=100)
    assert not h.set_state_and_update(True, 0)  # request at t=0
    assert not h.set_state_and_update(True, 99)
    assert h.set_state_and_update(True, 100)  # now >= t_req + delay
    assert not h.set_state_and_update(False, 101)  # leaving True takes 0 s
    h.set_state_and_update(True, 200)
    h.set_state_and_update(False, 250)  # a False cycle cancels the request
    assert not h.set_state_and_update(True, 300)
    assert not h.set_state_and_update(True, 399)
    assert h.set_state_and_update(True, 400)  # timer restarted at 300


def test_delays_are_float32_products_truncated_to_microseconds() -> None:
    assert seconds_to_us(2.0) == 2_000_000
    assert seconds_to_us(0.1) == 100_000
    assert seconds_to_us(-1.0) == 0


def test_delays_of_an_array_equal_the_scalar_ones() -> None:
    g = np.random.default_rng(5)
    values = np.concatenate(
        (g.uniform(-2.0, 30.0, 5000), g.integers(0, 3000, 500) / 100.0, [0.0, -0.0, 0.3, 1e-7])
    )
    expected = [seconds_to_us(float(v)) for v in values]
    assert seconds_to_us_array(values).tolist() == expected
    assert seconds_to_us_array(values).dtype == np.int64


def test_array_hysteresis_equals_scalar_on_random_sequences() -> None:
    g = np.random.default_rng(3)
    for _ in range(20):
        v = g.random(300) < 0.9
        t = np.cumsum(g.integers(5_000, 15_000, 300))
        expected = hysteresis_reference(v, t, True, 0, 200_000)
        np.testing.assert_array_equal(rise_delayed(v, t, 200_000), expected)
        grid = rise_delayed(np.stack([v, v], axis=1), t, np.array([200_000, 50_000]))
        np.testing.assert_array_equal(grid[:, 0], expected)
        np.testing.assert_array_equal(grid[:, 1], hysteresis_reference(v, t, True, 0, 50_000))


def test_auto_disarm_needs_a_takeoff_first() -> None:
    out = run(cycles(2000))  # armed on the ground for 20 s: landed, no takeoff
    assert out.landed.all() and not out.disarm.any() and out.armed.all()


def test_auto_disarm_fires_trig_time_plus_disarm_land_after_conditions_met() -> None:
    out = run(flight(1500, 100, 500))
    first_raw = 500 + int(np.argmax(out.landed_raw[500:]))
    (fired,) = np.flatnonzero(out.disarm)
    assert fired - first_raw == 200 + 200  # LNDFW_TRIG_TIME 2 s + COM_DISARM_LAND 2 s
    assert out.armed[fired] and not out.armed[fired + 1 :].any()


def test_disarm_freezes_the_detector_until_rearmed() -> None:
    n = 2000
    armed = np.ones(n, dtype=bool)
    armed[1200:1210] = False  # the pilot re-arms at cycle 1210
    air = np.zeros(n)
    air[100:500] = 15.0
    air[1300:] = 15.0
    out = run(cycles(n, armed=armed, airspeed_m_s=air))
    (fired,) = np.flatnonzero(out.disarm)
    assert not out.armed[fired + 1 : 1210].any() and out.armed[1210:].all()
    assert np.all(out.f_airspeed_m_s[fired + 1 : 1210] == out.f_airspeed_m_s[fired])
    assert out.landed_raw[fired + 1 : 1210].all()
    assert not out.landed[-1]  # flying again after the re-arm


def test_disarm_land_zero_or_negative_disables() -> None:
    for value in (0.0, -1.0):
        out = run(flight(1500, 100, 500), COM_DISARM_LAND=value)
        assert not out.disarm.any() and out.armed.all()


def test_false_landed_in_flight_disarms_in_the_air() -> None:
    """PX4 #18799: airspeed lost in flight, ground speed low (head wind): motor stops."""
    n = 2000
    valid = step(n, 800, 1.0, 0.0).astype(bool)
    air = np.full(n, 14.0)
    air[:100] = 0.0
    out = run(cycles(n, airspeed_m_s=air, airspeed_valid=valid, vx_m_s=2.0, vz_m_s=0.3))
    assert not out.landed[700]
    (fired,) = np.flatnonzero(out.disarm)
    assert 800 + 400 <= fired <= 800 + 420


def test_handling_before_hand_launch_arms_the_landing_disarm() -> None:
    """PX4 #12513: a shake in the hand flips landed -> flying -> landed, then disarms."""
    n = 1500
    ax = np.zeros(n)
    ax[300:320] = 25.0  # shaking: F_acc above 8 m/s^2 for a moment
    out = run(cycles(n, ax_m_s2=ax))
    assert not out.landed[310]
    assert out.disarm.any() and out.t_s[np.argmax(out.disarm)] == pytest.approx(7.2, abs=0.3)


def test_pre_flight_disarm_when_no_takeoff() -> None:
    """Exactly COM_DISARM_PRFLT after arming: Commander::handleAutoDisarm() has no
    COM_SPOOLUP_TIME term (fwland's docstring claimed one until issue 16)."""
    out = run(cycles(1000), COM_DISARM_PRFLT=3.0)
    assert int(np.argmax(out.disarm)) == 300
    later = run(cycles(1000, armed=np.arange(1000) >= 150), COM_DISARM_PRFLT=3.0)
    assert int(np.argmax(later.disarm)) == 450  # counted from the arming edge


def test_scalar_and_array_auto_disarm_agree() -> None:
    g = np.random.default_rng(5)
    n, p = 400, 3
    t = np.arange(n, dtype=np.int64) * 10_000
    armed = g.random(n) < 0.98
    landed = np.repeat(g.random((n // 20, p)) < 0.6, 20, axis=0)
    cdl = np.array([0.5, 1.0, -1.0])
    arr = disarm_landed_array(landed, takeoffs(landed, armed), armed, t, cdl)
    for j in range(p):
        ad = AutoDisarm(cdl[j], -1.0)
        rows = zip(armed, landed[:, j], t, strict=True)
        ref = [ad.update(bool(a), bool(lnd), int(tt)) for a, lnd, tt in rows]
        np.testing.assert_array_equal(arr[:, j], ref)


def test_fast_form_solves_rearm_and_clamp_without_the_reference() -> None:
    """Two flights with a re-arm between them, and a launch clamp while flying: extra
    passes with the derived armed state / clamp rows solve them, no reference fallback."""
    from fwland.core.params import make_params
    from fwland.detector.fast import run_grid
    from fwland.detector.reference import run_reference

    n = 2500
    armed = np.ones(n, dtype=bool)
    armed[1200:1210] = False
    air = np.zeros(n)
    air[100:500] = 15.0
    air[1300:1800] = 15.0
    waiting = np.zeros(n, dtype=bool)
    waiting[300:320] = True  # requested while flying: must not hold anything
    inputs = cycles(n, armed=armed, airspeed_m_s=air, launch_waiting=waiting)
    points = [make_params(overrides={"LNDFW_AIRSPD_MAX": a}) for a in (4.0, 6.0, 8.0)]
    expected = [run_reference(inputs, q) for q in points]
    grid = run_grid(inputs, points)
    assert grid.reference_points == 0
    for j, ref in enumerate(expected):
        assert ref.disarm.sum() == 2
        np.testing.assert_array_equal(grid.landed[:, j], ref.landed)
        np.testing.assert_array_equal(grid.disarm[:, j], ref.disarm)
        np.testing.assert_array_equal(grid.armed[:, j], ref.armed)
