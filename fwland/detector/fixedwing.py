"""PX4's fixed-wing land detector (SPEC 2) with commander auto-disarm (SPEC 3).

Two implementations, one truth (DESIGN rule 6):

- :func:`run_reference` steps one cycle at a time and reads like PX4's
  ``FixedwingLandDetector::_get_landed_state`` plus the ``LandDetector`` base cycle, with
  float32 state (numpy float32 scalars, like the firmware's ``float``).
- :func:`run_grid` evaluates many parameter sets at once. The filters have no parameters, so
  they run once per trace (a tight loop with exact float32 rounding); thresholds, the landed
  hysteresis and auto-disarm are then vectorised over the whole grid. Two things feed back
  into the filters: an auto-disarm freezes them until re-arm, and the launch/runway clamp
  depends on the previous landed state. Both are checked per point; the rare points whose
  gate differs from the shared one are recomputed (see :func:`run_grid`). Property tests prove
  the two forms equal on landed, raw, disarm and armed.

Faithfulness notes and deliberate deviations (each has a test):

- Float arithmetic is IEEE float32 without fused multiply-add (PX4 builds may contract
  ``a*x + b*u`` into an FMA; the difference is at most one ulp per step).
- Time is ``round(t_s * 1e6)`` microseconds; delays are ``(uint64)(f32(param) * 1e6f)``.
- The local position counts as fresh when ``round(lpos_age_s * 1e6) < timeout`` (PX4:
  ``hrt_elapsed_time(&lpos.timestamp) < 1_s``); a non-finite age means never received.
- Inputs are rounded to float32 first (PX4's topics carry float32).
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import product
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.detector.commander import AutoDisarm, disarm_landed_array, takeoffs
from fwland.detector.hysteresis import Hysteresis, rise_delayed, seconds_to_us
from fwland.detector.inputs import DetectorInputs
from fwland.params import ParamSet
from fwland.profiles import Profile

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
F32 = np.float32

# Filter coefficients x = a*x + b*u (SPEC 2.2 step 4, FixedwingLandDetector.cpp).
A_XY, B_XY = F32(0.97), F32(0.03)
A_Z, B_Z = F32(0.99), F32(0.01)
A_AS, B_AS = F32(0.95), F32(0.05)
A_ACC, B_ACC = F32(0.8), F32(0.18)  # leaky: DC gain 0.9 (SPEC 2.5)
A_ROT, B_ROT = F32(0.95), F32(0.05)
#: matrix::radians: deg * (float(M_PI) / 180.f), all float32.
DEG_TO_RAD_F32 = F32(F32(math.pi) / F32(180.0))


#: SPEC 9.1 output columns, in order.
OUTPUT_COLUMNS = (
    "t_s",
    "landed",
    "landed_raw",
    "f_vxy_m_s",
    "f_vz_m_s",
    "f_airspeed_m_s",
    "f_accel_m_s2",
    "f_rot_rad_s",
    "disarm",
)
FILTER_COLUMNS = OUTPUT_COLUMNS[3:8]


@dataclass(frozen=True)
class DetectorOutput:
    """One detector run; every array has shape ``(n,)`` (SPEC 9.1 output columns).

    ``f_*`` are the float32 filter states after each cycle (as float64). ``disarm`` is True on
    the cycle auto-disarm fires; ``armed`` is the effective armed state the detector used in
    that cycle (the input, or False after an auto-disarm until re-armed).
    """

    t_s: FloatArray
    landed: BoolArray
    landed_raw: BoolArray
    f_vxy_m_s: FloatArray
    f_vz_m_s: FloatArray
    f_airspeed_m_s: FloatArray
    f_accel_m_s2: FloatArray
    f_rot_rad_s: FloatArray
    disarm: BoolArray
    armed: BoolArray
    params: ParamSet | None = None

    def columns(self) -> dict[str, npt.NDArray[Any]]:
        """The SPEC 9.1 output columns in order."""
        return {n: getattr(self, n) for n in OUTPUT_COLUMNS}


@dataclass(frozen=True)
class GridOutput:
    """Detector outputs for many parameter points: arrays ``(n, P)``, column p = ``points[p]``."""

    points: tuple[ParamSet, ...]
    t_s: FloatArray
    landed: BoolArray
    landed_raw: BoolArray
    disarm: BoolArray
    armed: BoolArray

    def point(self, p: int) -> dict[str, npt.NDArray[Any]]:
        """Column ``p`` as a dict of ``(n,)`` arrays."""
        return {k: getattr(self, k)[:, p] for k in ("landed", "landed_raw", "disarm", "armed")}


# --- the reference: one cycle at a time, like the firmware ----------------------------------


@dataclass(frozen=True)
class _Cycle:
    """One cycle's topics, as the firmware sees them (float32 values)."""

    t_us: int
    armed: bool
    vx: np.float32
    vy: np.float32
    vz: np.float32
    v_xy_valid: bool
    lpos_age_s: float
    airspeed: np.float32
    airspeed_valid: bool
    ax: np.float32
    ay: np.float32
    wx: np.float32
    wy: np.float32
    wz: np.float32
    launch_waiting: bool
    runway_clamp: bool


def trigger_time_s(params: ParamSet) -> float:
    """LNDFW_TRIG_TIME, or the profile's fixed trigger time (px4-1.8, px4-1.11)."""
    fixed = params.profile_data.fixed_trig_time_s
    return fixed if fixed is not None else params["LNDFW_TRIG_TIME"]


class FixedwingLandDetector:
    """PX4 ``FixedwingLandDetector`` + ``LandDetector`` base, one :meth:`update` per cycle."""

    def __init__(self, params: ParamSet) -> None:
        self._profile: Profile = params.profile_data
        self._airspd_max = F32(params["LNDFW_AIRSPD_MAX"])
        self._xyacc_max = F32(params["LNDFW_XYACC_MAX"])  # alias of LNDFW_VELI_MAX
        self._vel_xy_max = F32(params["LNDFW_VEL_XY_MAX"])
        self._vel_z_max = F32(params["LNDFW_VEL_Z_MAX"])
        rot = params.get("LNDFW_ROT_MAX")
        self._rot_max_deg_s = F32(rot if rot is not None else math.inf)
        self._lpos_timeout_us = seconds_to_us(self._profile.lpos_timeout_s)
        # Persistent float32 state, 0 at boot, never reset on arm/disarm (SPEC 2.2).
        self._velocity_xy_filtered = F32(0)
        self._velocity_z_filtered = F32(0)
        self._airspeed_filtered = F32(0)
        self._xy_accel_filtered = F32(0)
        self._rotation_filtered = F32(0)
        self._landed_hysteresis = Hysteresis(True)  # landed = true at boot
        self._landed_hysteresis.set_hysteresis_time_from(
            False, seconds_to_us(trigger_time_s(params))
        )
        self._landed_hysteresis.set_hysteresis_time_from(True, 0)  # landed -> flying at once

    def filters(self) -> tuple[float, float, float, float, float]:
        """(F_xy, F_z, F_as, F_acc, F_rot) after the last cycle."""
        return (
            float(self._velocity_xy_filtered),
            float(self._velocity_z_filtered),
            float(self._airspeed_filtered),
            float(self._xy_accel_filtered),
            float(self._rotation_filtered),
        )

    def update(self, c: _Cycle) -> tuple[bool, bool]:
        """One LandDetector cycle: returns (landed, raw landed state)."""
        raw = self._get_landed_state(c)
        landed = self._landed_hysteresis.set_state_and_update(raw, c.t_us)
        return landed, raw

    def _lpos_fresh(self, c: _Cycle) -> bool:
        return math.isfinite(c.lpos_age_s) and round(c.lpos_age_s * 1e6) < self._lpos_timeout_us

    def _get_landed_state(self, c: _Cycle) -> bool:
        prof = self._profile
        if not c.armed:
            return True  # only trigger flight conditions if armed; filters freeze
        if (
            prof.launch_clamp
            and self._landed_hysteresis.state
            and (c.launch_waiting or c.runway_clamp)
        ):
            return True  # launch/runway-takeoff clamp holds landed (SPEC 2.2 step 2)
        if not self._lpos_fresh(c):
            return True  # local position timed out: assume landed (SPEC 2.2 step 3)

        airspeed_invalid = prof.airspeed_validity and not (
            c.airspeed_valid and math.isfinite(c.airspeed)
        )
        if prof.vxy_validity and not c.v_xy_valid:
            self._velocity_xy_filtered = F32(0)
        else:
            val = A_XY * self._velocity_xy_filtered + B_XY * np.sqrt(c.vx * c.vx + c.vy * c.vy)
            if np.isfinite(val):
                self._velocity_xy_filtered = val
        val = A_Z * self._velocity_z_filtered + B_Z * np.abs(c.vz)
        if np.isfinite(val):
            self._velocity_z_filtered = val
        if airspeed_invalid:
            self._airspeed_filtered = F32(0)  # hard reset (px4-1.18, px4-1.11)
        else:
            self._airspeed_filtered = A_AS * self._airspeed_filtered + B_AS * c.airspeed
        acc_hor = np.sqrt(c.ax * c.ax + c.ay * c.ay)
        self._xy_accel_filtered = A_ACC * self._xy_accel_filtered + B_ACC * acc_hor  # no guard
        rot = np.sqrt(c.wx * c.wx + c.wy * c.wy + c.wz * c.wz)
        val = A_ROT * self._rotation_filtered + B_ROT * rot
        if np.isfinite(val):
            self._rotation_filtered = val

        vel_xy_max = self._vel_xy_max
        if airspeed_invalid:
            vel_xy_max = vel_xy_max * F32(prof.invalid_airspeed_vxy_factor)
        rot_max = F32(math.inf)
        if prof.rotation_check and airspeed_invalid and not c.v_xy_valid:
            rot_max = self._rot_max_deg_s * DEG_TO_RAD_F32
        return bool(
            self._airspeed_filtered < self._airspd_max
            and self._velocity_xy_filtered < vel_xy_max
            and self._velocity_z_filtered < self._vel_z_max
            and self._xy_accel_filtered < self._xyacc_max
            and self._rotation_filtered < rot_max
        )


def _cycles(inputs: DetectorInputs) -> list[_Cycle]:
    cols = inputs.columns()
    with np.errstate(over="ignore"):
        f32 = {k: cols[k].astype(np.float32) for k in cols if cols[k].dtype == np.float64}
    t_us = np.round(inputs.t_s * 1e6).astype(np.int64)
    return [
        _Cycle(
            int(t_us[k]),
            bool(inputs.armed[k]),
            f32["vx_m_s"][k],
            f32["vy_m_s"][k],
            f32["vz_m_s"][k],
            bool(inputs.v_xy_valid[k]),
            float(inputs.lpos_age_s[k]),
            f32["airspeed_m_s"][k],
            bool(inputs.airspeed_valid[k]),
            f32["ax_m_s2"][k],
            f32["ay_m_s2"][k],
            f32["wx_rad_s"][k],
            f32["wy_rad_s"][k],
            f32["wz_rad_s"][k],
            bool(inputs.launch_waiting[k]),
            bool(inputs.runway_clamp[k]),
        )
        for k in range(inputs.n)
    ]


def run_reference(inputs: DetectorInputs, params: ParamSet) -> DetectorOutput:
    """Run the detector and auto-disarm cycle by cycle (the readable reference)."""
    n = inputs.n
    detector = FixedwingLandDetector(params)
    commander = AutoDisarm(params["COM_DISARM_LAND"], params["COM_DISARM_PRFLT"])
    landed, raw, disarm, armed = (np.zeros(n, dtype=np.bool_) for _ in range(4))
    filt = np.zeros((n, 5), dtype=np.float64)
    with np.errstate(all="ignore"):  # inf/NaN arithmetic is part of the model
        for k, cycle in enumerate(_cycles(inputs)):
            armed_k = commander.effective_armed(cycle.armed)
            landed[k], raw[k] = detector.update(_with_armed(cycle, armed_k))
            disarm[k] = commander.update(armed_k, bool(landed[k]), cycle.t_us)
            armed[k] = armed_k
            filt[k] = detector.filters()
    f = dict(zip(FILTER_COLUMNS, (filt[:, i] for i in range(5)), strict=True))
    return DetectorOutput(
        t_s=inputs.t_s,
        landed=landed,
        landed_raw=raw,
        disarm=disarm,
        armed=armed,
        params=params,
        **f,
    )


def _with_armed(c: _Cycle, armed: bool) -> _Cycle:
    if c.armed == armed:
        return c
    return _Cycle(**{**c.__dict__, "armed": armed})


# --- the fast form: filters once per trace, thresholds over the grid ------------------------


@dataclass(frozen=True)
class _Prepared:
    """Parameter-free per-cycle quantities for one trace and profile (shapes ``(n,)``)."""

    profile: Profile
    t_us: npt.NDArray[np.int64]
    armed_in: BoolArray
    fresh: BoolArray  # local position fresh
    clamp: BoolArray  # launch_waiting | runway_clamp, where the profile has the clamp
    xy_reset: BoolArray  # F_xy := 0
    as_invalid: BoolArray  # F_as := 0, 0.7 factor
    rot_check: BoolArray  # both speeds invalid
    b_u: tuple[FloatArray, ...]  # f32(b * u) per filter, as float64, filter order xy z as acc rot


def _prepare(inputs: DetectorInputs, profile: Profile) -> _Prepared:
    f32 = np.float32
    with np.errstate(over="ignore", invalid="ignore"):
        vx, vy, vz = (
            inputs.vx_m_s.astype(f32),
            inputs.vy_m_s.astype(f32),
            inputs.vz_m_s.astype(f32),
        )
        tas = inputs.airspeed_m_s.astype(f32)
        ax, ay = inputs.ax_m_s2.astype(f32), inputs.ay_m_s2.astype(f32)
        wx, wy, wz = (
            inputs.wx_rad_s.astype(f32),
            inputs.wy_rad_s.astype(f32),
            inputs.wz_rad_s.astype(f32),
        )
        b_u = (
            B_XY * np.sqrt(vx * vx + vy * vy),
            B_Z * np.abs(vz),
            B_AS * tas,
            B_ACC * np.sqrt(ax * ax + ay * ay),
            B_ROT * np.sqrt(wx * wx + wy * wy + wz * wz),
        )
        age_us = np.round(inputs.lpos_age_s * 1e6)
        fresh = np.isfinite(age_us) & (age_us < seconds_to_us(profile.lpos_timeout_s))
    n = inputs.n
    no = np.zeros(n, dtype=np.bool_)
    as_invalid = ~(inputs.airspeed_valid & np.isfinite(tas)) if profile.airspeed_validity else no
    return _Prepared(
        profile=profile,
        t_us=np.round(inputs.t_s * 1e6).astype(np.int64),
        armed_in=np.asarray(inputs.armed),
        fresh=np.asarray(fresh),
        clamp=(inputs.launch_waiting | inputs.runway_clamp) if profile.launch_clamp else no,
        xy_reset=~inputs.v_xy_valid if profile.vxy_validity else no,
        as_invalid=as_invalid,
        rot_check=(as_invalid & ~inputs.v_xy_valid) if profile.rotation_check else no,
        b_u=tuple(np.asarray(b, dtype=np.float64) for b in b_u),
    )


def _filter_pass(prep: _Prepared, gate: BoolArray) -> tuple[npt.NDArray[np.float32], ...]:
    """The five filters over the trace, updated where ``gate`` (else frozen). ``(n,)`` each.

    Exact float32: each product/sum is computed in float64 and rounded to float32 through a
    one-element ``array('f')``. A float32*float32 product is exact in float64, and rounding a
    float64 sum or square root of float32 operands to float32 equals the float32 operation
    (53 >= 2*24 + 2), so this matches the reference bit for bit.
    """
    n = gate.shape[0]
    r = array("f", [0.0])
    axy, az, aas, aacc, arot = (float(a) for a in (A_XY, A_Z, A_AS, A_ACC, A_ROT))
    bxy, bz, bas, bacc, brot = (b.tolist() for b in prep.b_u)
    xy_reset, as_reset = prep.xy_reset.tolist(), prep.as_invalid.tolist()
    fxy = fz = fas = facc = frot = 0.0
    out = [array("f", bytes(4 * n)) for _ in range(5)]
    oxy, oz, oas, oacc, orot = out
    isfinite = math.isfinite
    for k, g in enumerate(gate.tolist()):
        if g:
            if xy_reset[k]:
                fxy = 0.0
            else:
                r[0] = axy * fxy
                r[0] = r[0] + bxy[k]
                if isfinite(r[0]):
                    fxy = r[0]
            r[0] = az * fz
            r[0] = r[0] + bz[k]
            if isfinite(r[0]):
                fz = r[0]
            if as_reset[k]:
                fas = 0.0
            else:
                r[0] = aas * fas
                r[0] = r[0] + bas[k]
                fas = r[0]
            r[0] = aacc * facc
            r[0] = r[0] + bacc[k]
            facc = r[0]
            r[0] = arot * frot
            r[0] = r[0] + brot[k]
            if isfinite(r[0]):
                frot = r[0]
        oxy[k], oz[k], oas[k], oacc[k], orot[k] = fxy, fz, fas, facc, frot
    return tuple(np.frombuffer(o, dtype=np.float32) for o in out)


def _thresholds(points: Sequence[ParamSet]) -> dict[str, npt.NDArray[np.float32]]:
    """Per-point float32 thresholds, shape ``(P,)`` each."""
    prof = points[0].profile_data

    def col(name: str) -> npt.NDArray[np.float32]:
        return np.array([p[name] for p in points], dtype=np.float32)

    vxy = col("LNDFW_VEL_XY_MAX")
    rot = np.array([p.get("LNDFW_ROT_MAX", math.inf) for p in points], dtype=np.float32)
    return {
        "as": col("LNDFW_AIRSPD_MAX"),
        "acc": col("LNDFW_XYACC_MAX"),
        "xy": vxy,
        "xy_inv": vxy * F32(prof.invalid_airspeed_vxy_factor),
        "z": col("LNDFW_VEL_Z_MAX"),
        "rot": rot * DEG_TO_RAD_F32,
    }


def _raw_grid(
    prep: _Prepared,
    filt: tuple[npt.NDArray[np.float32], ...],
    gate: BoolArray,
    thr: Mapping[str, Any],
) -> BoolArray:
    """``raw`` ``(n, P)``: forced True where the gate is closed, else the five comparisons."""
    fxy, fz, fas, facc, frot = filt
    n, p = gate.shape[0], thr["as"].shape[0]
    raw = np.empty((n, p), dtype=np.bool_)
    np.less(fas[:, None], thr["as"][None, :], out=raw)
    raw &= fxy[:, None] < thr["xy"][None, :]
    raw &= fz[:, None] < thr["z"][None, :]
    raw &= facc[:, None] < thr["acc"][None, :]
    inv = np.flatnonzero(prep.as_invalid)
    if inv.size:  # 0.7 factor rows: redo the F_xy comparison with the scaled threshold
        others = (fas[inv, None] < thr["as"]) & (fz[inv, None] < thr["z"])
        others &= facc[inv, None] < thr["acc"]
        raw[inv] = others & (fxy[inv, None] < thr["xy_inv"][None, :])
    rows = np.flatnonzero(prep.rot_check)
    if rows.size:
        raw[rows] &= frot[rows, None] < thr["rot"][None, :]
    with np.errstate(invalid="ignore"):
        raw |= ~gate[:, None]
    return raw


def grid_points(base: ParamSet, grid: Mapping[str, Sequence[float]]) -> tuple[ParamSet, ...]:
    """The cartesian product of ``grid`` applied to ``base``; the first axis varies slowest."""
    names = list(grid)
    return tuple(
        base.with_values(dict(zip(names, combo, strict=True)))
        for combo in product(*(tuple(grid[name]) for name in names))
    )


#: Work on at most this many (cycle, point) cells at once (keeps the arrays in cache).
CHUNK_CELLS = 2_000_000


@dataclass(frozen=True)
class _Chunk:
    landed: BoolArray
    raw: BoolArray
    disarm: BoolArray
    armed: BoolArray
    exact: BoolArray  # (P,): False where the shared gate assumption failed


def _evaluate(
    prep: _Prepared,
    filt: tuple[npt.NDArray[np.float32], ...],
    gate: BoolArray,
    pts: Sequence[ParamSet],
) -> _Chunk:
    """Thresholds, hysteresis and auto-disarm for ``pts`` on filters computed with ``gate``.

    ``gate`` assumed: armed input, fresh position, clamp inactive. Points whose own feedback
    (auto-disarm, the clamp with landed False) would change the gate are flagged not exact,
    except the common case of a disarm that is never followed by a re-arm, which is patched:
    from the cycle after the disarm the detector is disarmed, so raw and landed stay True.
    """
    n, p = gate.shape[0], len(pts)
    t_us, armed_in = prep.t_us, prep.armed_in
    raw = _raw_grid(prep, filt, gate, _thresholds(pts))
    trig_us = np.array([seconds_to_us(trigger_time_s(q)) for q in pts], dtype=np.int64)
    landed = rise_delayed(raw, t_us, trig_us)
    exact = np.array([not np.float32(q["COM_DISARM_PRFLT"]) > 0 for q in pts], dtype=np.bool_)
    cdl = np.array([q["COM_DISARM_LAND"] for q in pts], dtype=np.float64)
    disarm = disarm_landed_array(landed, takeoffs(landed, armed_in), armed_in, t_us, cdl)
    armed = np.repeat(armed_in[:, None], p, axis=1)
    last_ok = np.full(p, n - 1, dtype=np.int64)  # gate assumption checked up to this cycle
    rearm = np.flatnonzero(armed_in[1:] & ~armed_in[:-1]) + 1
    for j in np.flatnonzero(disarm.any(axis=0)):
        kd = int(np.argmax(disarm[:, j]))
        if np.any(rearm > kd):
            exact[j] = False
            continue
        landed[kd + 1 :, j] = True
        raw[kd + 1 :, j] = True
        disarm[kd + 1 :, j] = False
        armed[kd + 1 :, j] = False
        last_ok[j] = kd
    rows = np.flatnonzero(prep.clamp & armed_in & prep.fresh)
    if rows.size:
        prev = np.ones((rows.size, p), dtype=np.bool_)
        nz = rows > 0
        prev[nz] = landed[rows[nz] - 1]
        opened = ~prev & (rows[:, None] <= last_ok[None, :])  # clamp would not hold: gate opens
        exact &= ~opened.any(axis=0)
    return _Chunk(landed, raw, disarm, armed, exact)


def run_grid(inputs: DetectorInputs, points: Sequence[ParamSet]) -> GridOutput:
    """Evaluate every parameter point on one trace; equal, exactly, to :func:`run_reference`.

    ``points`` must share one profile. Returns :class:`GridOutput` with ``(n, P)`` arrays.
    Cost: one filter pass for the trace plus a few vectorised operations per (cycle, point);
    points whose auto-disarm is followed by a re-arm, whose clamp meets landed False, or with
    COM_DISARM_PRFLT > 0 are recomputed with the reference (rare in practice).
    """
    pts = tuple(points)
    if not pts:
        raise ValueError("run_grid needs at least one parameter point")
    profiles = {q.profile for q in pts}
    if len(profiles) != 1:
        raise ValueError(f"run_grid points must share one profile, got {sorted(profiles)}")
    prep = _prepare(inputs, pts[0].profile_data)
    gate = prep.armed_in & prep.fresh & ~prep.clamp
    filt = _filter_pass(prep, gate)
    n, p = inputs.n, len(pts)
    out = {k: np.empty((n, p), dtype=np.bool_) for k in ("landed", "raw", "disarm", "armed")}
    step = max(1, CHUNK_CELLS // max(n, 1))
    for c0 in range(0, p, step):
        chunk = _evaluate(prep, filt, gate, pts[c0 : c0 + step])
        for k in out:
            out[k][:, c0 : c0 + step] = getattr(chunk, k)
        for j in np.flatnonzero(~chunk.exact):
            ref = run_reference(inputs, pts[c0 + j])
            out["landed"][:, c0 + j] = ref.landed
            out["raw"][:, c0 + j] = ref.landed_raw
            out["disarm"][:, c0 + j] = ref.disarm
            out["armed"][:, c0 + j] = ref.armed
    return GridOutput(pts, inputs.t_s, out["landed"], out["raw"], out["disarm"], out["armed"])


def run_fast(inputs: DetectorInputs, params: ParamSet) -> DetectorOutput:
    """One point through the fast form, with filter states (the ``fwland detect`` path).

    Falls back to :func:`run_reference` when the point's own feedback changes the filter gate.
    """
    prep = _prepare(inputs, params.profile_data)
    gate = prep.armed_in & prep.fresh & ~prep.clamp
    filt = _filter_pass(prep, gate)
    chunk = _evaluate(prep, filt, gate, (params,))
    if not chunk.exact[0]:
        return run_reference(inputs, params)
    armed = chunk.armed[:, 0]
    if not np.array_equal(armed, prep.armed_in):  # frozen after the disarm: hold the values
        kd = int(np.argmax(chunk.disarm[:, 0]))
        filt = tuple(np.concatenate((f[: kd + 1], np.repeat(f[kd], f.size - kd - 1))) for f in filt)
    f64 = {c: f.astype(np.float64) for c, f in zip(FILTER_COLUMNS, filt, strict=True)}
    return DetectorOutput(
        t_s=inputs.t_s,
        landed=chunk.landed[:, 0],
        landed_raw=chunk.raw[:, 0],
        disarm=chunk.disarm[:, 0],
        armed=armed,
        params=params,
        **f64,
    )
