"""px4-main (PX4 PR #28216): F_acc from the gravity-compensated earth-frame specific force.

Narrative tests of the one rule that separates px4-main from px4-1.18 (docs/profiles.md), each
run through the reference and both fast forms (``tests.helpers.run``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwland.core.errors import FwlandError
from fwland.core.params import make_params
from fwland.core.profiles import get_profile
from fwland.detector.inputs import require_attitude
from fwland.detector.reference import earth_horizontal_accel, run_reference
from tests.helpers import cycles, run

G = 9.80665


def quat(roll_deg: float, pitch_deg: float, yaw_deg: float) -> tuple[float, ...]:
    """Hamilton quaternion body FRD -> NED from 3-2-1 Euler angles (like PX4's Quatf(Eulerf))."""
    r, p, y = (math.radians(a) / 2 for a in (roll_deg, pitch_deg, yaw_deg))
    return (
        math.cos(r) * math.cos(p) * math.cos(y) + math.sin(r) * math.sin(p) * math.sin(y),
        math.sin(r) * math.cos(p) * math.cos(y) - math.cos(r) * math.sin(p) * math.sin(y),
        math.cos(r) * math.sin(p) * math.cos(y) + math.sin(r) * math.cos(p) * math.sin(y),
        math.cos(r) * math.cos(p) * math.sin(y) - math.sin(r) * math.sin(p) * math.cos(y),
    )


def at_rest(roll_deg: float, pitch_deg: float) -> dict[str, float]:
    """Body specific force of a vehicle at rest at that attitude: R^T (0, 0, -g)."""
    r, p = math.radians(roll_deg), math.radians(pitch_deg)
    return {
        "ax_m_s2": G * math.sin(p),
        "ay_m_s2": -G * math.sin(r) * math.cos(p),
        "az_m_s2": -G * math.cos(r) * math.cos(p),
    }


def attitude(n: int, q: tuple[float, ...]) -> dict[str, float]:
    return dict(zip(("q0", "q1", "q2", "q3"), q, strict=True))


@pytest.mark.parametrize(("roll", "pitch"), [(0.0, 15.0), (30.0, 0.0), (25.0, -10.0)])
def test_a_tilted_vehicle_at_rest_reads_zero_in_px4_main_and_g_sin_tilt_in_px4_1_18(
    roll: float, pitch: float
) -> None:
    n = 300
    cols = {**at_rest(roll, pitch), **attitude(n, quat(roll, pitch, 40.0))}
    old = run(cycles(n, **cols), "px4-1.18", COM_DISARM_LAND=-1)
    new = run(cycles(n, **cols), "px4-main", COM_DISARM_LAND=-1)
    body_xy = math.hypot(cols["ax_m_s2"], cols["ay_m_s2"])
    assert old.f_accel_m_s2[-1] == pytest.approx(0.9 * body_xy, rel=1e-5)  # leaky DC gain
    assert abs(new.f_accel_m_s2[-1]) < 1e-5
    if roll == 0.0:  # 15 deg of pitch: g sin 15 = 2.54 m/s^2, F_acc 2.28 (issue 16)
        assert old.f_accel_m_s2[-1] == pytest.approx(2.2843, abs=1e-4)


def test_a_threshold_between_the_two_decides_landed_in_the_hand() -> None:
    """Held 30 deg rolled at rest: px4-1.18's F_acc 4.41 is above LNDFW_XYACC_MAX 4 (flying,
    a premature takeoff in the hand); px4-main reads 0 and stays landed."""
    n = 400
    cols = {**at_rest(30.0, 5.0), **attitude(n, quat(30.0, 5.0, 0.0))}
    old = run(cycles(n, **cols), "px4-1.18", LNDFW_XYACC_MAX=4.0, COM_DISARM_LAND=-1)
    new = run(cycles(n, **cols), "px4-main", LNDFW_XYACC_MAX=4.0, COM_DISARM_LAND=-1)
    assert not old.landed[-1] and new.landed.all()


def test_a_coordinated_turn_reads_the_centripetal_acceleration_in_px4_main_only() -> None:
    """30 deg bank, level turn: the specific force is along body z (body x/y ~ 0), the earth
    frame sees the centripetal g tan 30 = 5.66 m/s^2: F_acc settles at 5.09 in px4-main."""
    n = 300
    bank = math.radians(30.0)
    cols = {"ax_m_s2": 0.0, "ay_m_s2": 0.0, "az_m_s2": -G / math.cos(bank)}
    cols |= attitude(n, quat(30.0, 0.0, 10.0))
    cols["airspeed_m_s"] = 20.0
    old = run(cycles(n, **cols), "px4-1.18", COM_DISARM_LAND=-1)
    new = run(cycles(n, **cols), "px4-main", COM_DISARM_LAND=-1)
    assert old.f_accel_m_s2[-1] == 0.0
    assert new.f_accel_m_s2[-1] == pytest.approx(0.9 * G * math.tan(bank), rel=1e-5)


def test_f_acc_does_not_step_until_the_attitude_is_received_then_it_does() -> None:
    """PX4: ``if (_vehicle_attitude_sub.copy(...))``: never published -> F_acc not updated."""
    n = 200
    q = np.tile(np.array(quat(0.0, 0.0, 0.0))[:, None], (1, n))
    q[:, :50] = np.nan
    received = np.arange(n) >= 50
    cols = {"ax_m_s2": 20.0, "az_m_s2": -G, "q_received": received}
    cols |= dict(zip(("q0", "q1", "q2", "q3"), q, strict=True))
    out = run(cycles(n, **cols), "px4-main", COM_DISARM_LAND=-1)
    assert not out.f_accel_m_s2[:50].any() and out.landed[:50].all()
    assert out.f_accel_m_s2[50] == pytest.approx(0.18 * 20.0, rel=1e-6)
    assert not out.landed[52]  # 20 m/s^2 passes 8 after 3 cycles, like the body form
    never = run(cycles(n, ax_m_s2=20.0), "px4-main", COM_DISARM_LAND=-1)
    assert not never.f_accel_m_s2.any()  # no q columns at all: F_acc frozen at boot's 0


def test_a_nan_quaternion_poisons_f_acc_for_good() -> None:
    """No isfinite guard on F_acc, no validity check on the attitude (like a NaN accel)."""
    n = 100
    q = np.tile(np.array(quat(0.0, 0.0, 0.0))[:, None], (1, n))
    q[:, 40] = np.nan
    cols = {"az_m_s2": -G, **dict(zip(("q0", "q1", "q2", "q3"), q, strict=True))}
    out = run(cycles(n, **cols), "px4-main", COM_DISARM_LAND=-1)
    assert np.isfinite(out.f_accel_m_s2[:40]).all() and np.isnan(out.f_accel_m_s2[40:]).all()
    assert not out.landed_raw[40:].any()


def test_the_quaternion_is_not_normalised_but_the_rotation_divides_by_its_norm() -> None:
    """``q * v * q.inversed()``: a quaternion of norm 2 gives the same vector up to float32
    rounding (the firmware never normalises vehicle_attitude.q)."""
    f = np.float32
    a = tuple(f(x) for x in (3.0, -4.0, -9.0))
    q1 = tuple(f(x) for x in quat(10.0, 20.0, 30.0))
    q2 = tuple(f(2 * x) for x in quat(10.0, 20.0, 30.0))
    e1, e2 = earth_horizontal_accel(q1, *a), earth_horizontal_accel(q2, *a)
    assert e1 == pytest.approx(float(e2), rel=1e-6)
    r = math.radians  # float64 check with the rotation matrix
    cr, sr, cp, sp, cy, sy = (
        math.cos(r(10)), math.sin(r(10)), math.cos(r(20)), math.sin(r(20)),
        math.cos(r(30)), math.sin(r(30)),
    )  # fmt: skip
    north = cp * cy * 3.0 + (sr * sp * cy - cr * sy) * -4.0 + (cr * sp * cy + sr * sy) * -9.0
    east = cp * sy * 3.0 + (sr * sp * sy + cr * cy) * -4.0 + (cr * sp * sy - sr * cy) * -9.0
    assert float(e1) == pytest.approx(math.hypot(north, east), rel=1e-6)


def test_the_old_profiles_ignore_the_attitude_columns() -> None:
    n = 200
    base = cycles(n, ax_m_s2=5.0, az_m_s2=-G)
    tilted = cycles(n, ax_m_s2=5.0, az_m_s2=-G, **attitude(n, quat(20.0, 30.0, 0.0)))
    for profile in ("px4-1.18", "px4-1.11", "px4-1.8"):
        a = run_reference(base, make_params(profile))
        b = run_reference(tilted, make_params(profile))
        np.testing.assert_array_equal(a.f_accel_m_s2, b.f_accel_m_s2)


def test_a_table_without_attitude_is_refused_for_px4_main_only() -> None:
    inputs = cycles(10)
    require_attitude(inputs, get_profile("px4-1.18"))  # fine
    with pytest.raises(FwlandError, match=r"in\.csv has no attitude, but px4-main needs it"):
        require_attitude(inputs, get_profile("px4-main"), "in.csv")
    require_attitude(cycles(10, **attitude(10, quat(0, 0, 0))), get_profile("px4-main"))
