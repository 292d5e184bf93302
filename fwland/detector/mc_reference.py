"""PX4's multicopter land detector with commander auto-disarm: the reference (docs/multicopter.md).

:class:`MulticopterLandDetector` steps one cycle at a time and reads like PX4's
``MulticopterLandDetector`` (``_get_freefall_state``, ``_get_ground_contact_state``,
``_get_maybe_landed_state``, ``_get_landed_state``) plus the ``LandDetector::Run`` base cycle,
with the release differences selected by the
:class:`~fwland.core.profiles_mc.MulticopterProfile` switches. State is float32 like the firmware
(numpy float32 scalars), time integer microseconds, each stage PX4's generic Hysteresis
(:class:`fwland.detector.hysteresis.Hysteresis`), auto-disarm the commander rule of
:mod:`fwland.detector.commander`. :func:`fwland.detector.mc_fast.run_mc_grid` evaluates many
parameter points at once; property tests prove the two equal.

Deviations from the firmware, deliberate (each tested in tests/unit/test_mc_detector.py):

- Topics are held, not queued: every row is the last value of every topic, re-read each cycle
  (PX4 reads hover_thrust_estimate and the setpoint only when a new message arrives). Re-reading a
  message is a no-op in every rule except one: after climb-rate control is switched back on, PX4
  keeps ``in_descend`` False until the next setpoint message, fwland evaluates the held setpoint
  at once (``test_held_setpoint_is_evaluated_when_climb_rate_control_returns``).
- The intermediate flags (``low_thrust`` ... ``close_to_ground_or_skipped``) are evaluated every
  cycle. PX4 skips some of them on early-return paths (disarmed, minimal thrust not met), which
  only changes the snapshot it publishes, never a stage (``in_descend``, which does feed the
  stages through the hover-thrust latch, is kept exactly)
  (``test_flags_are_evaluated_while_disarmed``).
- A local position never received (``lpos_age_s`` nan) is unavailable. PX4 compares against
  timestamp 0, which counts as fresh during the first second after boot, but its zeroed message
  has every validity flag false, which gives the same stages in every release
  (``test_never_received_local_position``).
- v1.11's descent intent also accepts an acceleration setpoint >= 100 m/s^2 (a reset signal of
  the position controller), and the seed rules return "maybe landed" before the first attitude
  message; neither is representable in the cycle table (no such column; rates are required),
  so neither is modelled.
- VTOL (``rotary_wing`` False: fixed-wing flight): the v1.14+ ``VtolLandDetector`` rule for
  every profile (maybe landed and landed "not armed", no free fall); v1.11-v1.13's airspeed
  rule and the older "false even when disarmed" are not modelled (docs/multicopter.md)
  (``test_a_vtol_in_fixed_wing_flight_is_never_maybe_landed_or_in_free_fall``).
- Float arithmetic is IEEE float32 without fused multiply-add; the commander's v1.13+ extras
  (COM_SPOOLUP_TIME, "landed amid a mission", throw launch) are not modelled (as for fixed-wing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from fwland.core.params import ParamSet
from fwland.core.profiles_mc import MulticopterProfile, get_mc_profile
from fwland.detector.commander import AutoDisarm
from fwland.detector.hysteresis import Hysteresis, seconds_to_us
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import (
    BOOT,
    DIST_FROM_GROUND_THRESHOLD_M,
    F32,
    FRESH_US,
    LAND_PHASE_TIME_US,
    MC_FLAG_COLUMNS,
    MC_FLOAT_COLUMNS,
    MIN_THRUST_HOLD_US,
    RANGE_SENSOR_FACTOR,
    SEED_SETPOINT_FRESH_US,
    WIDEN,
    McOutput,
    McStart,
    McThresholds,
    thresholds,
)

_NEVER = -1  # lpos_age_us of a local position never received


@dataclass(frozen=True)
class McCycle:
    """One cycle's topics as the firmware holds them (float32 values, integer microseconds)."""

    t_us: int
    armed: bool
    thrust: np.float32
    hte_hover_thrust: np.float32
    hte_valid: bool
    hte_age_us: int
    vx: np.float32
    vy: np.float32
    vz: np.float32
    z_deriv: np.float32
    v_xy_valid: bool
    v_z_valid: bool
    xy_valid: bool
    z_valid: bool
    lpos_age_us: int  # _NEVER when never received
    wx: np.float32
    wy: np.float32
    wz: np.float32
    ax: np.float32
    ay: np.float32
    az: np.float32
    climb_rate_control: bool
    vz_sp: np.float32
    vz_sp_age_us: int
    range_sensor: bool
    dist_bottom_valid: bool
    dist_bottom: np.float32
    rotary_wing: bool = True


@dataclass
class McFlags:
    """The intermediate conditions of one cycle (the output flag and float columns)."""

    ground_contact_raw: bool = True
    maybe_landed_raw: bool = True
    low_thrust: bool = False
    minimal_thrust: bool = False
    vertical_movement: bool = False
    horizontal_movement: bool = False
    rotational_movement: bool = False
    in_descend: bool = False
    close_to_ground_or_skipped: bool = True
    hover_thrust_norm: float = 0.0
    low_thrust_ceiling_norm: float = 0.0
    minimal_thrust_ceiling_norm: float = 0.0


class MulticopterLandDetector:
    """PX4 ``MulticopterLandDetector`` + ``LandDetector`` base, one :meth:`update` per cycle."""

    def __init__(self, params: ParamSet, start: McStart = BOOT) -> None:
        self._p: MulticopterProfile = get_mc_profile(params.profile)
        self._t: McThresholds = thresholds(params)
        self.freefall = Hysteresis(False)
        # booted True (landed); a replay may start them from the log (McStart)
        self.ground_contact = Hysteresis(start.ground_contact)
        self.maybe_landed = Hysteresis(start.maybe_landed)
        self.landed = Hysteresis(start.landed)
        self.freefall.set_hysteresis_time_from(False, self._t.ffall_us)
        self._min_thrust_8s = Hysteresis(False)
        self._min_thrust_8s.set_hysteresis_time_from(False, MIN_THRUST_HOLD_US)
        self._set_hysteresis_factor(1)
        # _update_params(): the hover thrust starts at MPC_THR_HOVER
        self._hover_thrust = self._t.thr_hover
        self._hte_last_valid_us = 0
        self._hte_valid = False  # _hover_thrust_estimate_valid
        self._in_descend = False
        self._dist_bottom_is_observable = False
        self._min_thrust_start_us = 0
        self._landed_time_us = 0
        self._now = 0
        self.flags = McFlags()

    # --- LandDetector::Run --------------------------------------------------------------------

    def update(self, c: McCycle) -> McFlags:
        """One cycle; afterwards the four Hysteresis states are the cycle's outputs."""
        self._now = c.t_us
        self.flags = McFlags()
        self._update_topics(c)
        if self._p.range_sensor_rules:
            if not self._dist_bottom_is_observable:
                self._dist_bottom_is_observable = c.range_sensor
            invalid = self._dist_bottom_is_observable and not c.dist_bottom_valid
            self._set_hysteresis_factor(RANGE_SENSOR_FACTOR if invalid else 1)
        now = c.t_us
        self.freefall.set_state_and_update(self._get_freefall_state(c), now)
        if self._p.seed_rules:  # free fall, landed, maybe landed, ground contact
            self.landed.set_state_and_update(self._get_landed_state(c), now)
            self.flags.maybe_landed_raw = self._get_maybe_landed_state(c)
            self.maybe_landed.set_state_and_update(self.flags.maybe_landed_raw, now)
            self.flags.ground_contact_raw = self._get_ground_contact_state(c)
            self.ground_contact.set_state_and_update(self.flags.ground_contact_raw, now)
        else:  # free fall, ground contact, maybe landed, landed
            self.flags.ground_contact_raw = self._get_ground_contact_state(c)
            self.ground_contact.set_state_and_update(self.flags.ground_contact_raw, now)
            self.flags.maybe_landed_raw = self._get_maybe_landed_state(c)
            self.maybe_landed.set_state_and_update(self.flags.maybe_landed_raw, now)
            self.landed.set_state_and_update(self._get_landed_state(c), now)
        return self.flags

    def _set_hysteresis_factor(self, factor: int) -> None:
        gc_us, ml_us, ld_us = self._t.stage_us[factor]
        self.ground_contact.set_hysteresis_time_from(False, gc_us)
        self.maybe_landed.set_hysteresis_time_from(False, ml_us)
        self.landed.set_hysteresis_time_from(False, ld_us)

    def _update_topics(self, c: McCycle) -> None:
        """The hover-thrust estimate, read while MPC_USE_HTE (v1.11+)."""
        if self._p.hte_rule == "none" or not self._t.use_hte:
            return
        if c.hte_valid:
            self._hover_thrust = c.hte_hover_thrust
            self._hte_last_valid_us = c.t_us - c.hte_age_us  # hte.timestamp
        if self._p.hte_rule == "last_message":
            self._hte_valid = c.hte_valid

    # --- shared pieces ------------------------------------------------------------------------

    def _lpos_fresh(self, c: McCycle, limit_us: int = FRESH_US) -> bool:
        return c.lpos_age_us != _NEVER and c.lpos_age_us < limit_us

    def _widened(self) -> bool:
        """Thresholds x2.5: while landed / maybe landed, or in the 2 s land phase."""
        if self._p.widening == "landed":
            return self.landed.state
        if self._p.widening == "maybe_landed":
            return self.maybe_landed.state
        return (self._now - self._landed_time_us) < LAND_PHASE_TIME_US

    def _land_speed_threshold(self) -> np.float32:
        """0.9 * max(MPC_LAND_SPEED, 0.1) (v1.12 and older)."""
        return F32(F32(0.9) * max(self._t.land_speed_m_s, F32(0.1)))

    def _ceilings(self, c: McCycle) -> None:
        """Low- and minimal-thrust ceilings and the flags that compare thrust with them."""
        t, f = self._t, self.flags
        hover = self._hover_thrust
        if self._p.seed_rules or self._p.low_thrust_param is not None:
            factor = t.low_factor
        else:
            factor = F32(0.6) if self._hte_valid else F32(0.3)
        low = F32(t.thr_min + (hover - t.thr_min) * factor)
        if c.climb_rate_control:
            minimal = F32(t.thr_min + (hover - t.thr_min) * t.min_factor)
        else:
            minimal = F32(t.manthr_min + F32(0.01))
        f.hover_thrust_norm = float(hover)
        f.low_thrust_ceiling_norm, f.minimal_thrust_ceiling_norm = float(low), float(minimal)
        f.low_thrust = bool(c.thrust <= low)
        f.minimal_thrust = bool(c.thrust <= minimal)

    def _min_thrust_timer(self, minimal: bool) -> bool:
        """``_min_thrust_start`` (<= v1.13): minimal thrust held > 8 s (updated while armed)."""
        if minimal:
            if self._min_thrust_start_us == 0:
                self._min_thrust_start_us = self._now
        else:
            self._min_thrust_start_us = 0
        start = self._min_thrust_start_us
        return start > 0 and (self._now - start) > MIN_THRUST_HOLD_US

    # --- the stages ---------------------------------------------------------------------------

    def _get_freefall_state(self, c: McCycle) -> bool:
        if not c.rotary_wing:  # VtolLandDetector: no free fall in fixed-wing mode
            return False
        acc_norm = np.sqrt(c.ax * c.ax + c.ay * c.ay + c.az * c.az)
        if self._p.freefall_params:
            thr = self._t.ffall_acc_m_s2
            if thr < F32(0.1) or thr > F32(10.0):  # "parameter set to zero or invalid"
                return False
            return bool(acc_norm < thr)
        return bool(acc_norm < self._t.ffall_acc_m_s2)

    def _get_ground_contact_state(self, c: McCycle) -> bool:
        if self._p.seed_rules:
            return self._ground_contact_seed(c)
        t, f, p = self._t, self.flags, self._p
        lpos = self._lpos_fresh(c)
        # vertical movement
        if p.vertical_rule == "z_deriv_fallback":
            thr = F32(t.z_vel_m_s * WIDEN) if self._widened() else t.z_vel_m_s
            still = lpos and (
                (c.v_z_valid and abs(c.vz) < thr) or (c.z_valid and abs(c.z_deriv) < thr)
            )
            f.vertical_movement = not still
        else:
            if p.vertical_rule == "land_speed":
                thr = min(F32(self._land_speed_threshold() * F32(0.5)), t.z_vel_m_s)
                if self._widened():
                    thr = F32(t.z_vel_m_s * WIDEN)
            else:  # plain
                thr = F32(t.z_vel_m_s * WIDEN) if self._widened() else t.z_vel_m_s
            f.vertical_movement = not (lpos and c.v_z_valid) or bool(abs(c.vz) > thr)
        # horizontal movement: v_xy.longerThan(LNDMC_XY_VEL_MAX)
        v2 = c.vx * c.vx + c.vy * c.vy
        f.horizontal_movement = lpos and c.v_xy_valid and bool(v2 > t.xy_vel_m_s * t.xy_vel_m_s)
        # hover-thrust estimate validity, kept while descending (v1.12+)
        if p.hte_rule == "recent":
            valid_now = (self._now - self._hte_last_valid_us) < FRESH_US
            if not self._in_descend or valid_now:
                self._hte_valid = valid_now
        self._ceilings(c)
        ground_contact = f.low_thrust
        # commanded descent (only with climb-rate control)
        if c.climb_rate_control:
            self._in_descend = self._descending(c)
            if not self.maybe_landed.state and not self.landed.state:
                ground_contact = ground_contact and self._in_descend
        else:
            self._in_descend = False
        f.in_descend = self._in_descend
        if p.range_sensor_rules:
            skip = not self._dist_bottom_is_observable or not c.dist_bottom_valid
            close = c.dist_bottom_valid and bool(c.dist_bottom < DIST_FROM_GROUND_THRESHOLD_M)
            f.close_to_ground_or_skipped = close or skip
        if not c.armed:
            return True
        return (
            f.close_to_ground_or_skipped
            and ground_contact
            and not f.horizontal_movement
            and not f.vertical_movement
        )

    def _descending(self, c: McCycle) -> bool:
        """The setpoint asks for a descent (``_in_descend``), NaN setpoints never do."""
        vz_sp, rule = c.vz_sp, self._p.descent_rule
        if not math.isfinite(vz_sp):
            return False
        if rule == "z_vel":
            return bool(vz_sp >= F32(F32(1.1) * self._t.z_vel_m_s))
        if rule == "fixed":
            return bool(vz_sp > F32(self._p.descent_vz_fixed_m_s))
        return bool(vz_sp >= self._land_speed_threshold())

    def _rotating(self, c: McCycle) -> bool:
        limit = self._t.rot_rad_s
        if self._widened():
            limit = F32(limit * WIDEN)
        if self._p.seed_rules:  # each axis, yaw included
            return bool(abs(c.wx) > limit or abs(c.wy) > limit or abs(c.wz) > limit)
        return bool(np.sqrt(c.wx * c.wx + c.wy * c.wy) > limit)

    def _get_maybe_landed_state(self, c: McCycle) -> bool:
        if self._p.seed_rules:
            return self._maybe_landed_seed(c)
        f = self.flags
        if not c.rotary_wing:  # VtolLandDetector in fixed-wing mode: MC logic not run
            f.rotational_movement = self._rotating(c)
            return not c.armed
        if self._p.min_thrust_8s_hysteresis:  # v1.14+: updated every cycle
            self._min_thrust_8s.set_state_and_update(f.minimal_thrust, self._now)
        f.rotational_movement = self._rotating(c)
        if not c.armed:
            return True
        if self._p.min_thrust_8s_hysteresis:
            held_8s = self._min_thrust_8s.state
        else:
            held_8s = self._min_thrust_timer(f.minimal_thrust)
        if not f.minimal_thrust or self.freefall.state or f.rotational_movement:
            return False
        if self._lpos_fresh(c) and c.v_z_valid:  # vertical velocity available
            return self.ground_contact.state
        return held_8s  # only thrust and rates known

    def _get_landed_state(self, c: McCycle) -> bool:
        if not c.rotary_wing:  # VtolLandDetector in fixed-wing mode
            return not c.armed
        if self._p.widening == "land_phase" and (c.armed or not self._p.seed_rules):
            # _landed_time: when maybe landed was first seen (<= v1.12; the seed rules only
            # while armed). The seed order sees last cycle's maybe landed here.
            if not self.maybe_landed.state:
                self._landed_time_us = 0
            elif self._landed_time_us == 0:
                self._landed_time_us = self._now
        return not c.armed or self.maybe_landed.state

    # --- the seed rules (v1.7 - v1.10) --------------------------------------------------------

    def _altitude_lock(self, c: McCycle) -> bool:
        return self._lpos_fresh(c, round(self._p.lpos_lock_timeout_s * 1e6)) and c.z_valid

    def _ground_contact_seed(self, c: McCycle) -> bool:
        t, f = self._t, self.flags
        land_speed = self._land_speed_threshold()
        if self._widened():
            f.vertical_movement = c.v_z_valid and bool(abs(c.vz) > F32(t.z_vel_m_s * WIDEN))
        else:
            half = F32(land_speed * F32(0.5))
            limit = F32(F32(0.5) * land_speed) if half < t.z_vel_m_s else t.z_vel_m_s
            f.vertical_movement = c.v_z_valid and bool(abs(c.z_deriv) > limit)
        f.horizontal_movement = bool(np.sqrt(c.vx * c.vx + c.vy * c.vy) > t.xy_vel_m_s)
        self._ceilings(c)
        fresh_sp = c.vz_sp_age_us < SEED_SETPOINT_FRESH_US
        f.in_descend = (
            c.climb_rate_control
            and fresh_sp
            and math.isfinite(c.vz)
            and bool(c.vz_sp >= land_speed)
        )
        if not c.armed or c.lpos_age_us == _NEVER:
            return True
        if not c.v_z_valid:
            return False
        hit_ground = f.in_descend and not f.vertical_movement
        alt_lock = self._altitude_lock(c)
        pos_lock = alt_lock and c.xy_valid
        return (
            (f.low_thrust or hit_ground)
            and (not f.horizontal_movement or not pos_lock)
            and (not f.vertical_movement or not alt_lock)
        )

    def _maybe_landed_seed(self, c: McCycle) -> bool:
        f = self.flags
        self._ceilings(c)
        f.rotational_movement = self._rotating(c)
        if not c.armed:
            return True
        if not c.rotary_wing:  # VtolLandDetector in fixed-wing mode
            return False
        held_8s = self._min_thrust_timer(f.minimal_thrust)
        if not self._altitude_lock(c) and not f.rotational_movement:
            return held_8s
        return self.ground_contact.state and f.minimal_thrust and not f.rotational_movement


def mc_cycles(inputs: MulticopterInputs) -> list[McCycle]:
    """The rows of ``inputs`` as :class:`McCycle` (float32, integer microseconds)."""
    cols = inputs.columns()
    with np.errstate(over="ignore"):
        f32 = {k: v.astype(np.float32) for k, v in cols.items() if v.dtype == np.float64}
    t_us = np.round(inputs.t_s * 1e6).astype(np.int64)

    def us(a: np.ndarray) -> list[int]:
        return [_NEVER if not math.isfinite(x) else round(x * 1e6) for x in a.tolist()]

    hte_age, lpos_age, sp_age = us(inputs.hte_age_s), us(inputs.lpos_age_s), us(inputs.vz_sp_age_s)
    out = []
    for k in range(inputs.n):
        out.append(
            McCycle(
                t_us=int(t_us[k]),
                armed=bool(inputs.armed[k]),
                thrust=f32["thrust_norm"][k],
                hte_hover_thrust=f32["hte_hover_thrust_norm"][k],
                hte_valid=bool(inputs.hte_valid[k]),
                hte_age_us=hte_age[k],
                vx=f32["vx_m_s"][k],
                vy=f32["vy_m_s"][k],
                vz=f32["vz_m_s"][k],
                z_deriv=f32["z_deriv_m_s"][k],
                v_xy_valid=bool(inputs.v_xy_valid[k]),
                v_z_valid=bool(inputs.v_z_valid[k]),
                xy_valid=bool(inputs.xy_valid[k]),
                z_valid=bool(inputs.z_valid[k]),
                lpos_age_us=lpos_age[k],
                wx=f32["wx_rad_s"][k],
                wy=f32["wy_rad_s"][k],
                wz=f32["wz_rad_s"][k],
                ax=f32["ax_m_s2"][k],
                ay=f32["ay_m_s2"][k],
                az=f32["az_m_s2"][k],
                climb_rate_control=bool(inputs.climb_rate_control[k]),
                vz_sp=f32["vz_sp_m_s"][k],
                vz_sp_age_us=sp_age[k],
                range_sensor=bool(inputs.range_sensor[k]),
                dist_bottom_valid=bool(inputs.dist_bottom_valid[k]),
                dist_bottom=f32["dist_bottom_m"][k],
                rotary_wing=bool(inputs.rotary_wing[k]),
            )
        )
    return out


def start_commander(params: ParamSet, start: McStart) -> AutoDisarm:
    """The commander's auto-disarm in the state ``start`` describes (booted: disarmed)."""
    commander = AutoDisarm(params["COM_DISARM_LAND"], params["COM_DISARM_PRFLT"])
    commander.was_landed = start.landed  # the published landed state before the first row
    armed_us = start.armed_since_us
    if armed_us is None:
        return commander
    commander.was_armed = True
    commander.have_taken_off_since_arming = start.taken_off
    prflt = commander.disarm_prflt_s
    if not start.taken_off and np.float32(prflt) > 0:  # fed True since arming
        commander.hysteresis.set_hysteresis_time_from(False, seconds_to_us(prflt))
        commander.hysteresis.set_state_and_update(True, armed_us)
    return commander


def run_mc_reference(
    inputs: MulticopterInputs, params: ParamSet, start: McStart = BOOT
) -> McOutput:
    """Run the multicopter detector and auto-disarm cycle by cycle (the readable reference),
    from PX4's boot or from ``start``."""
    n = inputs.n
    if n:
        start.check(float(inputs.t_s[0]))
    detector = MulticopterLandDetector(params, start)
    commander = start_commander(params, start)
    stages = {k: np.zeros(n, dtype=np.bool_) for k in ("gc", "ml", "ld", "ff", "armed", "disarm")}
    flags: dict[str, Any] = {k: np.zeros(n, dtype=np.bool_) for k in MC_FLAG_COLUMNS}
    floats: dict[str, Any] = {k: np.zeros(n, dtype=np.float64) for k in MC_FLOAT_COLUMNS}
    with np.errstate(all="ignore"):  # inf/NaN arithmetic is part of the model
        for k, cycle in enumerate(mc_cycles(inputs)):
            armed_k = commander.effective_armed(cycle.armed)
            if armed_k != cycle.armed:
                cycle = replace(cycle, armed=armed_k)
            fl = detector.update(cycle)
            stages["gc"][k] = detector.ground_contact.state
            stages["ml"][k] = detector.maybe_landed.state
            stages["ld"][k] = detector.landed.state
            stages["ff"][k] = detector.freefall.state
            stages["disarm"][k] = commander.update(armed_k, detector.landed.state, cycle.t_us)
            stages["armed"][k] = armed_k
            for name in MC_FLAG_COLUMNS:
                flags[name][k] = getattr(fl, name)
            for name in MC_FLOAT_COLUMNS:
                floats[name][k] = getattr(fl, name)
    return McOutput(
        t_s=inputs.t_s,
        ground_contact=stages["gc"],
        maybe_landed=stages["ml"],
        landed=stages["ld"],
        freefall=stages["ff"],
        armed=stages["armed"],
        disarm=stages["disarm"],
        params=params,
        **flags,
        **floats,
    )
