"""The multicopter land detector against hand-computed cases, release by release.

Every case runs the reference (:func:`run_mc_reference`) and checks, through :func:`both`, that
the fast form (one point with every column, and the grid form) gives the same result. Times in
the comments are worked out from PX4's rules (docs/multicopter.md); traces start at t = 10 s
unless a test is about the boot (PX4 compares some timestamps with 0).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from fwland.core.params import ParamSet, make_params
from fwland.detector.mc_fast import run_mc_fast, run_mc_grid
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import BOOT, MC_OUTPUT_COLUMNS, McOutput, McStart, thresholds
from fwland.detector.mc_reference import run_mc_reference

F32 = np.float32


def mc_cycles(n: int, rate_hz: float = 100.0, t0: float = 10.0, **cols: Any) -> MulticopterInputs:
    """``n`` cycles of an armed quadcopter idling on the ground (thrust 0.05, at rest), with
    ``cols`` (scalars or arrays) replacing any column."""
    t = t0 + np.arange(n) / rate_hz
    base: dict[str, Any] = {
        "t_s": t,
        "armed": True,
        "thrust_norm": 0.05,
        "vx_m_s": 0.0,
        "vy_m_s": 0.0,
        "vz_m_s": 0.0,
        "wx_rad_s": 0.0,
        "wy_rad_s": 0.0,
        "wz_rad_s": 0.0,
        "ax_m_s2": 0.0,
        "ay_m_s2": 0.0,
        "az_m_s2": -9.81,
        "climb_rate_control": True,
    }
    base.update(cols)
    return MulticopterInputs.from_columns({k: np.broadcast_to(v, (n,)) for k, v in base.items()})


def both(inputs: MulticopterInputs, params: ParamSet, start: McStart = BOOT) -> McOutput:
    """The reference run, after checking that the fast and grid forms agree with it."""
    ref = run_mc_reference(inputs, params, start)
    fast = run_mc_fast(inputs, params, start)
    for name in MC_OUTPUT_COLUMNS:
        np.testing.assert_array_equal(getattr(fast, name), getattr(ref, name), err_msg=name)
    grid = run_mc_grid(inputs, [params], start)
    assert grid.reference_points == 0
    for name, arr in grid.point(0).items():
        np.testing.assert_array_equal(arr, getattr(ref, name), err_msg=name)
    return ref


def rise_time(t: np.ndarray, x: np.ndarray, after: float = -1.0) -> float:
    """Time of the first False -> True of ``x`` after ``after``."""
    k = np.flatnonzero(x[1:] & ~x[:-1] & (t[1:] > after)) + 1
    assert k.size, "no rise"
    return round(float(t[k[0]]), 6)


def touchdown(
    n: int = 400, at: float = 11.0, rate_hz: float = 100.0, **cols: Any
) -> MulticopterInputs:
    """Flying (thrust 0.5) until ``at``, then on the ground at idle thrust 0.1 with a descent
    setpoint of 0.5 m/s (above every release's descent threshold) and no motion."""
    t = np.asarray(cols.pop("t_s", 10.0 + np.arange(n) / rate_hz))
    values: dict[str, Any] = {"t_s": t, "thrust_norm": np.where(t < at, 0.5, 0.1), "vz_sp_m_s": 0.5}
    values.update(cols)
    return mc_cycles(n, **values)


# --- stage times ------------------------------------------------------------------------------


def test_v1_16_stages_take_a_third_of_lndmc_trig_time_each() -> None:
    out = both(touchdown(), make_params("px4-mc-1.16"))
    t = out.t_s
    # boots landed; thrust 0.5 drops all three stages in the first cycle (same-cycle order)
    assert not out.landed[t < 12.0].any() and not out.ground_contact[0]
    # 1 s / 3 = 333 333 us (float32 1e6/3 truncated); on a 10 ms grid the next row after +0.3333
    assert rise_time(t, out.ground_contact) == 11.34  # conditions from 11.00
    assert rise_time(t, out.maybe_landed) == 11.68  # needs the ground-contact state: 11.34 +
    assert rise_time(t, out.landed) == 12.02  # 11.68 + 0.3333
    assert thresholds(make_params("px4-mc-1.16")).stage_us[1] == (333_333,) * 3


def test_v1_11_and_v1_8_have_fixed_stage_times() -> None:
    out = both(touchdown(vz_sp_m_s=0.7), make_params("px4-mc-1.11"))  # >= 0.9 MPC_LAND_SPEED
    t = out.t_s
    assert (rise_time(t, out.ground_contact), rise_time(t, out.maybe_landed)) == (11.35, 11.6)
    assert rise_time(t, out.landed) == 11.9
    # seed rules, 50 Hz: landed, maybe landed, ground contact each see last cycle's next stage
    seed = both(touchdown(n=200, rate_hz=50.0, vz_sp_m_s=np.nan), make_params("px4-mc-1.8"))
    t = seed.t_s
    assert rise_time(t, seed.ground_contact) == 11.36  # 11.00 + 0.35 on a 20 ms grid
    assert rise_time(t, seed.maybe_landed) == 11.64  # from 11.38 (sees 11.36's state) + 0.25
    assert rise_time(t, seed.landed) == 11.96  # from 11.66 + 0.3


def test_v1_18_has_300_ms_stages_and_x3_with_an_invalid_range_sensor() -> None:
    p18 = make_params("px4-mc-1.18")
    out = both(touchdown(), p18)
    t = out.t_s
    assert [rise_time(t, getattr(out, s)) for s in ("ground_contact", "maybe_landed")] == [
        11.3,
        11.6,
    ]
    assert rise_time(t, out.landed) == 11.9
    # a range sensor that has been seen and now reads invalid: 0.9 s per stage
    slow = both(touchdown(n=500, range_sensor=True, dist_bottom_valid=False), p18)
    assert rise_time(slow.t_s, slow.ground_contact) == 11.9
    assert rise_time(slow.t_s, slow.landed) == 13.7
    assert slow.close_to_ground_or_skipped.all()  # the < 1 m check is skipped while invalid


def test_range_sensor_must_read_below_1_m_for_ground_contact() -> None:
    p = make_params("px4-mc-1.16")
    far = both(touchdown(range_sensor=True, dist_bottom_valid=True, dist_bottom_m=2.0), p)
    assert not far.ground_contact[150:].any() and not far.close_to_ground_or_skipped[150]
    near = both(touchdown(range_sensor=True, dist_bottom_valid=True, dist_bottom_m=0.5), p)
    assert rise_time(near.t_s, near.landed) == 12.02  # valid and close: factor 1
    # a range sensor seen once stays "observable": invalid later -> factor 3 (1 s per stage)
    seen = np.zeros(400, dtype=bool)
    seen[5] = True
    once = both(touchdown(range_sensor=seen, dist_bottom_valid=False), p)
    assert rise_time(once.t_s, once.ground_contact) == 12.0
    # the v1.11 detector has no range-sensor rules
    old = both(
        touchdown(vz_sp_m_s=0.7, range_sensor=True, dist_bottom_m=2.0), make_params("px4-mc-1.11")
    )
    assert rise_time(old.t_s, old.ground_contact) == 11.35


# --- thrust ceilings ----------------------------------------------------------------------------


def test_low_thrust_ceiling_is_0_3_or_0_6_with_a_valid_hover_thrust_estimate() -> None:
    p = make_params("px4-mc-1.16")  # MPC_THR_MIN 0.12, MPC_THR_HOVER 0.5
    no_hte = both(touchdown(thrust_norm=0.3), p)
    assert no_hte.low_thrust_ceiling_norm[50] == F32(0.12 + (0.5 - 0.12) * 0.3)  # 0.234
    assert not no_hte.low_thrust.any() and not no_hte.ground_contact[1:].any()
    hte = both(touchdown(thrust_norm=0.3, hte_valid=True, hte_hover_thrust_norm=0.5), p)
    assert hte.low_thrust_ceiling_norm[50] == F32(F32(0.12) + (F32(0.5) - F32(0.12)) * F32(0.6))
    assert hte.low_thrust.all() and hte.ground_contact.all()  # held since boot
    assert not hte.maybe_landed.any()  # 0.3 is above the minimal-thrust ceiling
    # the estimate replaces MPC_THR_HOVER in both ceilings: 0.12 + (0.7 - 0.12) x 0.6 / x 0.1
    high = both(touchdown(hte_valid=True, hte_hover_thrust_norm=0.7), p)
    assert high.hover_thrust_norm[0] == F32(0.7)
    assert high.low_thrust_ceiling_norm[0] == F32(F32(0.12) + (F32(0.7) - F32(0.12)) * F32(0.6))
    assert high.minimal_thrust_ceiling_norm[0] == F32(F32(0.12) + (F32(0.7) - F32(0.12)) * F32(0.1))
    # an estimate older than 1 s is not valid (0.3); MPC_USE_HTE = 0 ignores it altogether
    stale = both(
        touchdown(thrust_norm=0.3, hte_valid=True, hte_hover_thrust_norm=0.5, hte_age_s=1.5), p
    )
    assert not stale.low_thrust.any()
    off = both(
        touchdown(hte_valid=True, hte_hover_thrust_norm=0.7), p.with_values({"MPC_USE_HTE": 0})
    )
    assert (off.hover_thrust_norm == F32(0.5)).all()


def test_hover_thrust_estimate_stays_valid_while_descending() -> None:
    """v1.12+: "continue using valid hover thrust if it became invalid during descent"."""
    t = 10.0 + np.arange(500) / 100.0
    inputs = mc_cycles(
        500,
        thrust_norm=0.5,
        hte_valid=True,
        hte_hover_thrust_norm=0.5,
        hte_age_s=np.maximum(t - 11.5, 0.0),  # the last message was at 11.5 s
        vz_sp_m_s=np.where(t < 13.0, 0.5, 0.0),  # descending until 13 s
    )
    out = both(inputs, make_params("px4-mc-1.16"))
    k = np.searchsorted(t, [12.8, 13.0, 13.02])
    six, three = F32(F32(0.12) + F32(0.38) * F32(0.6)), F32(F32(0.12) + F32(0.38) * F32(0.3))
    assert out.low_thrust_ceiling_norm[k[0]] == six  # 1.3 s old, but still descending
    assert out.low_thrust_ceiling_norm[k[1]] == six  # this cycle's latch saw in_descend (12.99)
    assert out.low_thrust_ceiling_norm[k[2]] == three
    assert out.in_descend[k[0]] and not out.in_descend[k[1]]


def test_worked_example_seed_minimal_thrust_ceiling() -> None:
    """The brief's example: 0.1 + (0.5 - 0.1) x 0.2 = 0.18 (LNDMC_THR_RANGE 0.2)."""
    p = make_params("px4-mc-1.8", {"LNDMC_THR_RANGE": 0.2, "MPC_THR_MIN": 0.1})
    thrust = np.array([0.18, 0.1801, 0.1799, 0.2])
    out = both(mc_cycles(4, rate_hz=50.0, thrust_norm=thrust), p)
    assert out.minimal_thrust_ceiling_norm[0] == pytest.approx(0.18, abs=1e-7)
    assert out.minimal_thrust_ceiling_norm[0] == F32(F32(0.1) + (F32(0.5) - F32(0.1)) * F32(0.2))
    assert out.minimal_thrust.tolist() == [True, False, True, False]
    default = both(mc_cycles(1, rate_hz=50.0), make_params("px4-mc-1.8"))  # PX4 default 0.1
    assert default.minimal_thrust_ceiling_norm[0] == pytest.approx(0.12 + 0.38 * 0.1, abs=1e-7)


def test_minimal_thrust_without_climb_rate_control_is_manthr_min_plus_0_01() -> None:
    p = make_params("px4-mc-1.16")  # MPC_MANTHR_MIN 0.08
    out = both(
        touchdown(climb_rate_control=False, thrust_norm=np.where(np.arange(400) < 100, 0.5, 0.085)),
        p,
    )
    assert out.minimal_thrust_ceiling_norm[0] == F32(F32(0.08) + F32(0.01))
    assert rise_time(out.t_s, out.landed) == 12.02  # no descent needed without climb-rate control
    above = both(touchdown(climb_rate_control=False, thrust_norm=0.095), p)
    assert not above.minimal_thrust.any() and not above.maybe_landed[1:].any()


# --- movement, descent and the feedback of the stages ---------------------------------------------


def test_ground_contact_needs_a_descent_setpoint_under_climb_rate_control() -> None:
    p = make_params("px4-mc-1.16")  # in_descend: setpoint >= 1.1 x 0.25 = 0.275 m/s
    assert not both(touchdown(vz_sp_m_s=np.nan), p).ground_contact[1:].any()
    assert not both(touchdown(vz_sp_m_s=0.27), p).ground_contact[1:].any()
    ok = both(touchdown(vz_sp_m_s=0.28), p)
    assert ok.in_descend.all() and rise_time(ok.t_s, ok.ground_contact) == 11.34
    # once maybe landed, the descent is not needed any more
    t = ok.t_s
    after = both(touchdown(vz_sp_m_s=np.where(t < 12.5, 0.5, 0.0)), p)
    assert after.landed[t >= 12.02].all() and after.ground_contact[t >= 11.34].all()


def test_v1_16_falls_back_to_z_deriv_and_v1_13_does_not() -> None:
    biased = {"vz_m_s": 0.4, "z_deriv_m_s": 0.05}  # the SITL log's biased vz on the ground
    new = both(touchdown(**biased), make_params("px4-mc-1.16"))
    assert not new.vertical_movement[150:].any() and rise_time(new.t_s, new.landed) == 12.02
    old = both(touchdown(**biased), make_params("px4-mc-1.13", {"LNDMC_Z_VEL_MAX": 0.25}))
    assert old.vertical_movement[1:].all() and not old.ground_contact[1:].any()
    # z_deriv only counts with a valid altitude (row 0: boot maybe landed widens to 0.625)
    invalid = both(touchdown(z_valid=False, **biased), make_params("px4-mc-1.16"))
    assert invalid.vertical_movement[1:].all() and not invalid.vertical_movement[0]


def test_thresholds_are_x2_5_once_landed() -> None:
    p = make_params("px4-mc-1.16")  # 0.25 m/s, 20 deg/s = 0.349 rad/s
    on_ground = both(mc_cycles(300, vz_m_s=0.5, wx_rad_s=0.6), p)  # boots landed
    assert on_ground.landed.all() and not on_ground.vertical_movement.any()
    assert not on_ground.rotational_movement.any()  # 0.6 < 2.5 x 0.349
    flying = both(touchdown(vz_m_s=np.where(np.arange(400) < 100, 0.0, 0.5)), p)
    assert flying.vertical_movement[150:].all() and not flying.ground_contact[1:].any()
    spin = both(touchdown(wx_rad_s=0.6), p)
    assert spin.rotational_movement[1:].all() and not spin.maybe_landed[1:].any()
    # v1.12 widens for 2 s after maybe landed was first seen (here: boot, _landed_time 10.0):
    # 0.5 m/s is below 2.5 x 0.3 until 12.0 s, then above min(0.45 x 0.7, 0.3) = 0.3
    p12 = make_params("px4-mc-1.12", {"LNDMC_Z_VEL_MAX": 0.3})
    t = 10.0 + np.arange(300) / 100.0
    late = both(mc_cycles(300, vz_m_s=np.where(t < 11.0, 0.0, 0.5)), p12)
    assert late.landed[t < 12.0].all() and not late.landed[t >= 12.0].any()
    assert not late.vertical_movement[t < 12.0].any() and late.vertical_movement[t >= 12.0].all()
    # v1.13 widens while maybe landed: the same trace stays landed
    p13 = make_params("px4-mc-1.13", {"LNDMC_Z_VEL_MAX": 0.3})
    assert both(mc_cycles(300, vz_m_s=np.where(t < 11.0, 0.0, 0.5)), p13).landed.all()


def test_only_thrust_and_rates_known_needs_8_s() -> None:
    stale = {"lpos_age_s": 2.0}  # no fresh local position: vertical movement assumed
    new = both(touchdown(n=1100, **stale), make_params("px4-mc-1.16"))
    assert not new.ground_contact[1:].any()
    # 8 s Hysteresis from 11.00 -> 19.00, then maybe landed + 1/3 s, landed + 1/3 s
    assert rise_time(new.t_s, new.maybe_landed) == 19.34 and rise_time(new.t_s, new.landed) == 19.68
    # v1.13 and older: _min_thrust_start, "now - start > 8 s" (strictly) -> 19.01
    old = both(touchdown(n=1100, **stale), make_params("px4-mc-1.13"))
    assert rise_time(old.t_s, old.maybe_landed) == 19.35


def test_free_fall_takes_0_3_s_and_blocks_maybe_landed() -> None:
    t = 10.0 + np.arange(200) / 100.0
    falling = (t >= 10.5) & (t < 11.2)
    out = both(mc_cycles(200, az_m_s2=np.where(falling, -1.0, -9.81)), make_params("px4-mc-1.16"))
    assert rise_time(t, out.freefall) == 10.8
    assert not out.maybe_landed[(t >= 10.8) & (t < 11.2)].any()
    assert out.freefall[t >= 11.2].sum() == 0  # falls at once


# --- auto-disarm ----------------------------------------------------------------------------------


def test_landing_auto_disarm_after_a_takeoff_and_preflight_disarm() -> None:
    p = make_params("px4-mc-1.16")  # COM_DISARM_LAND 2 s, COM_DISARM_PRFLT 10 s
    out = both(touchdown(n=500), p)
    t = out.t_s
    assert t[out.disarm].tolist() == [14.02]  # landed 12.02 + 2 s
    assert not out.armed[t > 14.02].any() and out.armed[t <= 14.02].all()
    # armed on the ground without a takeoff: disarmed COM_DISARM_PRFLT after arming
    t1 = 10.0 + np.arange(1200) / 100.0
    idle = both(mc_cycles(1200, armed=t1 >= 10.5), p)
    assert t1[idle.disarm].tolist() == [20.5]
    never = both(mc_cycles(1200, armed=t1 >= 10.5), p.with_values({"COM_DISARM_PRFLT": -1}))
    assert not never.disarm.any()


# --- a start other than the boot (replays of logs that start armed) ------------------------------


def test_a_start_in_flight_has_no_boot_transitions_and_disarms_after_the_landing() -> None:
    p = make_params("px4-mc-1.16")
    flying = touchdown(n=500)  # thrust 0.5 until 11.0 s, then idle on the ground
    in_air = McStart(False, False, False, armed_since_s=5.0, taken_off=True)
    out = both(flying, p, in_air)
    t = out.t_s
    assert not out.landed[t < 11.0].any() and not out.ground_contact[t < 11.0].any()
    # ground contact 11.34, maybe landed 11.68, landed 12.02 (1/3 s each), disarm 2 s later
    assert rise_time(t, out.landed) == 12.02 and t[out.disarm].tolist() == [14.02]
    # from the boot the first row is a takeoff (landed boots True, drops in that row), one
    # the log never had; the in-flight start has none (landed False before and after row 0)
    booted = both(flying, p)
    assert not booted.landed[:100].any() and not booted.ground_contact[:100].any()
    assert not in_air.landed and not out.landed[0]


def test_an_armed_start_counts_the_preflight_disarm_from_its_arming_time() -> None:
    p = make_params("px4-mc-1.16")  # COM_DISARM_PRFLT 10 s
    idle = mc_cycles(1100)  # armed from 10.0 s, on the ground
    armed_early = McStart(armed_since_s=3.0)  # landed, armed 7 s before the first row
    assert idle.t_s[both(idle, p, armed_early).disarm].tolist() == [13.0]
    assert idle.t_s[both(idle, p).disarm].tolist() == [20.0]  # boot: armed at the first row
    taken_off = McStart(armed_since_s=3.0, taken_off=True)  # landed after a flight
    assert idle.t_s[both(idle, p, taken_off).disarm].tolist() == [12.0]  # 2 s from row 0
    with pytest.raises(ValueError, match="after the first row"):
        run_mc_reference(idle, p, McStart(armed_since_s=10.5))
    with pytest.raises(ValueError, match="needs armed_since_s"):
        McStart(taken_off=True)


# --- VTOL ---------------------------------------------------------------------------------------


def test_a_vtol_in_fixed_wing_flight_is_never_maybe_landed_or_in_free_fall() -> None:
    t = 10.0 + np.arange(400) / 100.0
    fixed_wing = (t >= 10.5) & (t < 12.0)
    falling = (t >= 10.6) & (t < 11.5)
    inputs = mc_cycles(
        400,
        rotary_wing=~fixed_wing,
        az_m_s2=np.where(falling, -1.0, -9.81),
        climb_rate_control=False,  # no descent gate on ground contact
    )  # idle on the ground: every multicopter condition holds
    out = both(inputs, make_params("px4-mc-1.16"))
    assert out.landed[t < 10.5].all() and not out.landed[fixed_wing].any()
    assert not out.maybe_landed[fixed_wing].any() and not out.freefall.any()
    assert out.ground_contact.all()  # ground contact is the multicopter logic throughout
    # back in hover: maybe landed 12.0 + 1/3 s, landed + 1/3 s
    assert rise_time(t, out.maybe_landed) == 12.34 and rise_time(t, out.landed) == 12.68
    disarmed = both(mc_cycles(400, armed=False, rotary_wing=False), make_params("px4-mc-1.16"))
    assert disarmed.landed.all()  # "only trigger if disarmed" in fixed-wing mode


# --- the seed rules (v1.7 - v1.10) ----------------------------------------------------------------


def test_seed_rules_altitude_lock_and_three_axis_rotation() -> None:
    p = make_params("px4-mc-1.10")
    # yaw counts in the seed rules (not from v1.11 on)
    yaw = both(touchdown(n=200, rate_hz=50.0, wz_rad_s=1.0, vz_sp_m_s=np.nan), p)
    assert yaw.rotational_movement[40:].all() and not yaw.maybe_landed[1:].any()
    assert not both(touchdown(wz_rad_s=1.0), make_params("px4-mc-1.16")).rotational_movement.any()
    # without an altitude lock, vertical movement is ignored for ground contact
    moving = {"z_deriv_m_s": 1.0, "vz_m_s": 1.0}
    locked = both(touchdown(n=200, rate_hz=50.0, **moving), p)
    assert not locked.ground_contact[1:].any()
    unlocked = both(touchdown(n=200, rate_hz=50.0, z_valid=False, **moving), p)
    assert rise_time(unlocked.t_s, unlocked.ground_contact) == 11.36


# --- deviations from the firmware (listed in fwland.detector.mc_reference) ------------------------


def test_held_setpoint_is_evaluated_when_climb_rate_control_returns() -> None:
    climb = np.ones(100, dtype=bool)
    climb[20:40] = False
    out = both(mc_cycles(100, vz_sp_m_s=0.5, climb_rate_control=climb), make_params("px4-mc-1.16"))
    # PX4 keeps in_descend False until the next setpoint message; fwland re-reads the held one
    assert out.in_descend[40] and not out.in_descend[20:40].any()


def test_flags_are_evaluated_while_disarmed() -> None:
    out = both(mc_cycles(50, armed=False, thrust_norm=0.5, vz_m_s=1.0), make_params("px4-mc-1.16"))
    assert out.ground_contact_raw.all() and out.landed.all()
    assert not out.low_thrust.any() and out.vertical_movement.all()  # PX4 returns before some


def test_never_received_local_position() -> None:
    never = {"lpos_age_s": np.nan}
    new = both(touchdown(**never), make_params("px4-mc-1.16"))
    assert new.vertical_movement.all() and not new.horizontal_movement.any()
    assert not new.ground_contact[1:].any()
    # the seed rules: no local position yet -> ground contact (lpos.timestamp == 0)
    seed = both(touchdown(n=200, rate_hz=50.0, thrust_norm=0.5, **never), make_params("px4-mc-1.8"))
    assert seed.ground_contact_raw.all()


def test_boot_timestamps_are_compared_with_zero_like_px4() -> None:
    """PX4 keeps timestamps at 0 before the first message: the hover-thrust estimate counts as
    valid (0.6) during the first second after boot, and (v1.12) the land phase lasts 2 s."""
    out = both(mc_cycles(200, t0=0.0), make_params("px4-mc-1.16"))
    six, three = F32(F32(0.12) + F32(0.38) * F32(0.6)), F32(F32(0.12) + F32(0.38) * F32(0.3))
    assert out.low_thrust_ceiling_norm[50] == six and out.low_thrust_ceiling_norm[150] == three


def test_time_is_integer_microseconds_and_jitter_is_handled() -> None:
    rng = np.random.default_rng(3)
    t = 10.0 + np.cumsum(rng.uniform(0.007, 0.013, 400))
    inputs = touchdown(t_s=t)
    out = both(inputs, make_params("px4-mc-1.16"))
    start = t[np.argmax(t >= 11.0)]
    k = np.flatnonzero(out.ground_contact[1:] & ~out.ground_contact[:-1]) + 1
    # the first row at least 333 333 us after the first row with the conditions met
    expected = np.flatnonzero(np.round(t * 1e6) >= round(start * 1e6) + 333_333)[0]
    assert k[0] == expected


def test_points_the_passes_cannot_solve_fall_back_to_the_reference_and_are_counted(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from fwland.detector import mc_fast

    monkeypatch.setattr(mc_fast, "MAX_PASSES", 1)  # the first guess is wrong at the landing
    inputs, p = touchdown(), make_params("px4-mc-1.16")
    grid = run_mc_grid(inputs, [p, p.with_values({"LNDMC_TRIG_TIME": 2.0})])
    assert grid.reference_points == 2 and grid.passes == 1
    np.testing.assert_array_equal(grid.landed[:, 0], run_mc_reference(inputs, p).landed)
