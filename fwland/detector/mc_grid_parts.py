"""The multicopter fast form, part 1: what does not depend on the feedback (see
:mod:`fwland.detector.mc_grid`).

Every stage condition of ``MulticopterLandDetector`` is a comparison of a parameter-free signal
with a threshold. :func:`prepare` computes the parameter-free signals once per trace;
:func:`features` evaluates each comparison once per *distinct* threshold (a 21 x 21 grid over
LNDMC_Z_VEL_MAX x LNDMC_ROT_MAX has 21 vertical and 21 rotation columns, not 441), including the
comparisons that only differ by the x2.5 widening (a "narrow" and a "wide" column), the commanded
descent, the hover thrust and its estimate's validity latch, the thrust ceilings, free fall and the
8 s hysteresis. The solver picks each point's column with an index (``Features.*_idx``).

The array forms of PX4's Hysteresis and of the commander live here too: :func:`rise` (a stage:
rises after its delay, falls at once; per-cycle x3 factor), :func:`active_run_start` (the
``_min_thrust_start`` / ``_landed_time`` timers that only count some cycles) and
:func:`auto_disarm` (COM_DISARM_LAND and COM_DISARM_PRFLT).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.params import ParamSet
from fwland.core.profiles_mc import MulticopterProfile
from fwland.detector.hysteresis import seconds_to_us
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import (
    DIST_FROM_GROUND_THRESHOLD_M,
    F32,
    FRESH_US,
    MIN_THRUST_HOLD_US,
    SEED_SETPOINT_FRESH_US,
    WIDEN,
    McThresholds,
    thresholds,
)

BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]
F32Array = npt.NDArray[np.float32]


@dataclass(frozen=True)
class Prepared:
    """Parameter-free per-cycle signals of one trace (shapes ``(n,)``), float32 like PX4."""

    profile: MulticopterProfile
    t_us: IntArray
    armed_in: BoolArray
    thrust: F32Array
    climb: BoolArray
    lpos: BoolArray  # local position fresh (< 1 s)
    never: BoolArray  # local position never received
    lock: BoolArray  # seed rules: altitude lock (fresh < 0.5 s and z valid)
    pos_lock: BoolArray  # seed rules: position lock
    v_z_valid: BoolArray
    z_valid: BoolArray
    v_xy_valid: BoolArray
    abs_vz: F32Array
    abs_zd: F32Array
    vz_finite: BoolArray
    v2: F32Array  # vx^2 + vy^2
    vxy: F32Array  # sqrt(v2)
    rot_xy: F32Array  # |(wx, wy)|
    rot_axes: F32Array  # max(|wx|, |wy|, |wz|) ignoring NaN (NaN only if all three are)
    acc: F32Array  # specific-force norm
    vz_sp: F32Array
    sp_fresh: BoolArray  # seed rules: setpoint younger than 0.5 s
    hte_hover: F32Array
    hte_valid: BoolArray
    hte_t_us: IntArray  # timestamp of the held hover-thrust-estimate message
    close_or_skip: BoolArray
    factor3: BoolArray  # stage times x3 (range sensor seen and now invalid)


def _us(values: npt.NDArray[np.float64]) -> IntArray:
    with np.errstate(invalid="ignore"):
        out = np.where(np.isfinite(values), np.round(values * 1e6), -1.0)
    return out.astype(np.int64)


def prepare(inputs: MulticopterInputs, profile: MulticopterProfile) -> Prepared:
    """The parameter-free signals of ``inputs`` for ``profile``."""
    f32 = np.float32
    with np.errstate(over="ignore", invalid="ignore"):
        c = {k: v.astype(f32) for k, v in inputs.columns().items() if v.dtype == np.float64}
        vx, vy, wx, wy, wz = c["vx_m_s"], c["vy_m_s"], c["wx_rad_s"], c["wy_rad_s"], c["wz_rad_s"]
        ax, ay, az = c["ax_m_s2"], c["ay_m_s2"], c["az_m_s2"]
        v2 = vx * vx + vy * vy
        axes = np.fmax(np.fmax(np.abs(wx), np.abs(wy)), np.abs(wz))  # NaN only if all are
        rot_xy = np.sqrt(wx * wx + wy * wy)
        acc = np.sqrt(ax * ax + ay * ay + az * az)
        vxy = np.sqrt(v2)
    t_us = np.round(inputs.t_s * 1e6).astype(np.int64)
    age = _us(inputs.lpos_age_s)
    never = age < 0
    lpos = ~never & (age < FRESH_US)
    lock = ~never & (age < round(profile.lpos_lock_timeout_s * 1e6)) & inputs.z_valid
    n = inputs.n
    if profile.range_sensor_rules:
        observable = np.logical_or.accumulate(inputs.range_sensor)
        close = inputs.dist_bottom_valid & (c["dist_bottom_m"] < DIST_FROM_GROUND_THRESHOLD_M)
        skip = ~observable | ~inputs.dist_bottom_valid
        close_or_skip, factor3 = close | skip, observable & ~inputs.dist_bottom_valid
    else:
        close_or_skip, factor3 = np.ones(n, np.bool_), np.zeros(n, np.bool_)
    return Prepared(
        profile=profile,
        t_us=t_us,
        armed_in=np.asarray(inputs.armed),
        thrust=c["thrust_norm"],
        climb=np.asarray(inputs.climb_rate_control),
        lpos=lpos,
        never=never,
        lock=lock,
        pos_lock=lock & inputs.xy_valid,
        v_z_valid=np.asarray(inputs.v_z_valid),
        z_valid=np.asarray(inputs.z_valid),
        v_xy_valid=np.asarray(inputs.v_xy_valid),
        abs_vz=np.abs(c["vz_m_s"]),
        abs_zd=np.abs(c["z_deriv_m_s"]),
        vz_finite=np.isfinite(c["vz_m_s"]),
        v2=v2,
        vxy=vxy,
        rot_xy=rot_xy,
        rot_axes=axes,
        acc=acc,
        vz_sp=c["vz_sp_m_s"],
        sp_fresh=_us(inputs.vz_sp_age_s) < SEED_SETPOINT_FRESH_US,
        hte_hover=c["hte_hover_thrust_norm"],
        hte_valid=np.asarray(inputs.hte_valid),
        hte_t_us=t_us - _us(inputs.hte_age_s),
        close_or_skip=close_or_skip,
        factor3=factor3,
    )


# --- array forms of the hysteresis, the timers and the commander -------------------------------


def elapsed_index(t_us: IntArray, delay_us: int) -> IntArray:
    """For each row k the last row j with ``t_us[j] + delay_us <= t_us[k]``, -1 when none."""
    return (np.searchsorted(t_us, t_us - np.int64(delay_us), side="right") - 1).astype(np.int64)


def last_index(mask: BoolArray) -> IntArray:
    """Index of the last True at or before each row along axis 0 (-1 when none yet)."""
    n = mask.shape[0]
    idx = np.arange(n, dtype=np.int64).reshape((n,) + (1,) * (mask.ndim - 1))
    return np.maximum.accumulate(np.where(mask, idx, np.int64(-1)), axis=0)


def next_index(mask: BoolArray) -> IntArray:
    """Index of the first True at or after each row along axis 0 (``n`` when none), with one
    extra row ``n`` (= ``n``) so that ``next_index(m)[k + 1]`` is always defined."""
    n = mask.shape[0]
    idx = np.arange(n, dtype=np.int64).reshape((n,) + (1,) * (mask.ndim - 1))
    marks = np.where(mask, idx, np.int64(n))
    out = np.minimum.accumulate(marks[::-1], axis=0)[::-1]
    return np.concatenate((out, np.full((1, *mask.shape[1:]), n, dtype=np.int64)), axis=0)


def rise(
    cond: BoolArray,
    t_us: IntArray,
    delay_us: int | Sequence[int] | IntArray,
    init: bool,
    delay3_us: int | Sequence[int] | IntArray | None = None,
    factor3: BoolArray | None = None,
) -> BoolArray:
    """PX4's Hysteresis for a stage: True -> False at once, False -> True once ``cond`` has
    held for the delay; ``cond`` is ``(n,)`` or ``(n, P)``, ``delay_us`` one value or one per
    column. With ``factor3`` (``(n,)``) the delay of row j is ``delay3_us`` where it is True.

    The state at k is True iff the current run of True (from row s) contains a row j with
    ``t_j >= t_s + delay_j`` (the delay in force at j), or the run is the initial one and the
    state starts True. Per delay value: the last row of each factor up to k decides.
    """
    lf = last_index(~cond)
    two_d = cond.ndim == 2
    p = cond.shape[1] if two_d else 1
    d1 = np.broadcast_to(np.asarray(delay_us, dtype=np.int64), (p,))
    d3 = d1 if delay3_us is None else np.broadcast_to(np.asarray(delay3_us, dtype=np.int64), (p,))
    use3 = factor3 is not None and bool(factor3.any())
    if use3:
        assert factor3 is not None
        last1, last3 = last_index(~factor3), last_index(factor3)
    out = np.empty(cond.shape, dtype=np.bool_)
    pairs = np.stack((d1, d3), axis=1)
    uniq, inverse = np.unique(pairs, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    for g, (a, b) in enumerate(uniq.tolist()):
        cols = np.flatnonzero(inverse == g)
        if use3:
            e1, e3 = elapsed_index(t_us, int(a)), elapsed_index(t_us, int(b))
            e = np.maximum(
                np.where(last1 >= 0, e1[np.maximum(last1, 0)], -1),
                np.where(last3 >= 0, e3[np.maximum(last3, 0)], -1),
            )
        else:
            e = elapsed_index(t_us, int(a))
        if two_d:
            sub = lf[:, cols]
            res = sub < e[:, None]
            if init:
                res |= sub < 0
            out[:, cols] = res
        else:
            out[:] = (lf < e) | (init & (lf < 0))
    return out


def active_run_start(active: BoolArray, hit: BoolArray, t_us: IntArray) -> IntArray:
    """The start time of PX4's ``if (!hit) start = 0; else if (start == 0) start = now;``,
    executed only on ``active`` rows: per row, the time of the first active row after the last
    active non-hit row, or -1 while that row is still ahead (time 0 leaves ``start`` unset, so
    a start at t = 0 moves to the next active row). Shapes ``(n,)`` or ``(n, P)`` (broadcast).
    """
    active, hit = np.broadcast_arrays(active, hit)
    n = t_us.shape[0]
    reset = last_index(active & ~hit)
    nxt = next_index(active)
    start = np.take_along_axis(nxt, reset + 1, axis=0)
    if n and t_us[0] == 0:  # only row 0 can have t = 0
        start = np.where(start == 0, nxt[1:2], start)
    k = np.arange(n, dtype=np.int64).reshape((n,) + (1,) * (active.ndim - 1))
    t_start = np.append(t_us, -1)[start]
    return np.asarray(np.where(start <= k, t_start, np.int64(-1)))


def auto_disarm(
    landed: BoolArray,
    armed: BoolArray,
    t_us: IntArray,
    land_us: Sequence[int | None],
    prflt_us: Sequence[int | None],
) -> BoolArray:
    """The commander's auto-disarm (:class:`fwland.detector.commander.AutoDisarm`) on ``(n, P)``
    landed and (effective) armed states; ``None`` delays are disabled (parameter <= 0).

    A takeoff is an armed landed True -> False (the detector boots landed). After a takeoff in
    the current armed period the hysteresis is fed ``landed`` (COM_DISARM_LAND): it fires once
    a landed run after the takeoff has lasted the delay. Before it, it is fed True
    (COM_DISARM_PRFLT): it fires the delay after the arming cycle. Returns ``disarm`` ``(n, P)``.
    """
    n, p = landed.shape
    prev_landed = np.concatenate((np.ones((1, p), np.bool_), landed[:-1]))
    prev_armed = np.concatenate((np.zeros((1, p), np.bool_), armed[:-1]))
    takeoff = armed & prev_landed & ~landed
    arm_start = last_index(armed & ~prev_armed)
    taken_off = last_index(takeoff) >= arm_start
    out = np.zeros((n, p), dtype=np.bool_)
    lf = None
    for col in range(p):
        d_land, d_pre = land_us[col], prflt_us[col]
        fire = np.zeros(n, dtype=np.bool_)
        if d_land is not None:
            if lf is None:
                lf = last_index(~landed)
            fire |= taken_off[:, col] & (lf[:, col] < elapsed_index(t_us, d_land))
        if d_pre is not None:
            a = arm_start[:, col]
            due = t_us >= t_us[np.maximum(a, 0)] + np.int64(d_pre)
            fire |= ~taken_off[:, col] & (a >= 0) & due
        out[:, col] = armed[:, col] & fire
    return out


def latch_disarm(armed_in: BoolArray, disarm: BoolArray) -> BoolArray:
    """The armed state the detector sees: the input, False from the cycle after a disarm until
    the input goes False (``AutoDisarm.effective_armed``). ``armed_in`` ``(n,)``, ``disarm``
    ``(n, P)``."""
    last_d = last_index(disarm)
    before = np.concatenate((np.full((1, disarm.shape[1]), -1, np.int64), last_d[:-1]))
    last_off = last_index(~armed_in)[:, None]
    return np.asarray(armed_in[:, None] & ~(before > last_off))


def delays_us(value_s: float) -> int | None:
    """A commander delay parameter in microseconds, ``None`` when disabled (<= 0)."""
    return seconds_to_us(value_s) if np.float32(value_s) > 0 else None


# --- the comparisons, once per distinct threshold ----------------------------------------------


@dataclass(frozen=True)
class Column:
    """``(n, G)`` values for G distinct thresholds and the group of each point (``(P,)``)."""

    values: npt.NDArray[Any]
    idx: IntArray

    def of(self, cols: IntArray) -> npt.NDArray[Any]:
        """The ``(n, len(cols))`` values of the points ``cols``."""
        return np.asarray(self.values[:, self.idx[cols]])


def grouped(
    thr: Sequence[McThresholds],
    key: Callable[[McThresholds], Hashable],
    build: Callable[[McThresholds], object],
) -> Column:
    """Evaluate ``build(t)`` (an ``(n,)`` array) once per distinct ``key(t)``."""
    keys: dict[Hashable, int] = {}
    idx = np.empty(len(thr), dtype=np.int64)
    arrays: list[npt.NDArray[Any]] = []
    for p, t in enumerate(thr):
        k = key(t)
        if k not in keys:
            keys[k] = len(arrays)
            arrays.append(np.asarray(build(t)))
        idx[p] = keys[k]
    return Column(np.stack(arrays, axis=1), idx)


def _pick(column: Column, thr: Sequence[McThresholds], t: McThresholds) -> npt.NDArray[Any]:
    """The ``(n,)`` values of ``column`` for thresholds ``t`` (identity lookup in ``thr``)."""
    p = next(i for i, x in enumerate(thr) if x is t)
    return np.asarray(column.values[:, column.idx[p]])


@dataclass(frozen=True)
class Features:
    """Every parameter-dependent comparison that does not depend on the feedback."""

    vert_narrow: Column
    vert_wide: Column
    horiz: Column
    rot_narrow: Column
    rot_wide: Column
    in_descend: Column
    low: Column
    minimal: Column
    hover: Column
    low_ceiling: Column
    min_ceiling: Column
    freefall: Column
    min8: Column | None  # v1.14+ 8 s hysteresis (else the armed-only timer, per pass)


def _land_speed_threshold(t: McThresholds) -> np.float32:
    return F32(F32(0.9) * max(t.land_speed_m_s, F32(0.1)))


def features(prep: Prepared, points: Sequence[ParamSet]) -> tuple[Features, list[McThresholds]]:
    """The comparisons of every distinct threshold, and each point's thresholds."""
    pf = prep.profile
    thr = [thresholds(q) for q in points]
    with np.errstate(invalid="ignore", over="ignore"):
        vert_n, vert_w = _vertical(prep, thr)
        if pf.seed_rules:
            horiz = grouped(thr, lambda t: t.xy_vel_m_s, lambda t: prep.vxy > t.xy_vel_m_s)
            rot_sig = prep.rot_axes
        else:
            horiz = grouped(
                thr,
                lambda t: t.xy_vel_m_s,
                lambda t: prep.lpos & prep.v_xy_valid & (prep.v2 > t.xy_vel_m_s * t.xy_vel_m_s),
            )
            rot_sig = prep.rot_xy
        rot_n = grouped(thr, lambda t: t.rot_rad_s, lambda t: rot_sig > t.rot_rad_s)
        rot_w = grouped(thr, lambda t: t.rot_rad_s, lambda t: rot_sig > F32(t.rot_rad_s * WIDEN))
        desc_key = _descent_key(pf)
        in_desc = grouped(thr, desc_key, lambda t: _descending(prep, t))
        hover = grouped(thr, _hte_key, lambda t: _hover(prep, t))
        valid = grouped(thr, lambda t: (_hte_key(t), desc_key(t)), lambda t: _hte_valid(prep, t))

        def low_ceiling(t: McThresholds) -> F32Array:
            hv = _pick(hover, thr, t)
            if pf.seed_rules or pf.low_thrust_param is not None:
                factor: F32Array | np.float32 = t.low_factor
            else:
                ok = _pick(valid, thr, t)
                factor = np.where(ok, F32(0.6), F32(0.3)).astype(np.float32)
            return np.asarray(t.thr_min + (hv - t.thr_min) * factor, dtype=np.float32)

        def min_ceiling(t: McThresholds) -> F32Array:
            hv = _pick(hover, thr, t)
            auto = t.thr_min + (hv - t.thr_min) * t.min_factor
            manual = F32(t.manthr_min + F32(0.01))
            return np.where(prep.climb, auto, manual).astype(np.float32)

        def low_key(t: McThresholds) -> Hashable:
            return (_hte_key(t), desc_key(t), t.thr_min, t.low_factor)

        def min_key(t: McThresholds) -> Hashable:
            return (_hte_key(t), t.thr_min, t.min_factor, t.manthr_min)

        low_c = grouped(thr, low_key, low_ceiling)
        min_c = grouped(thr, min_key, min_ceiling)
        low = Column(prep.thrust[:, None] <= low_c.values, low_c.idx)
        minimal = Column(prep.thrust[:, None] <= min_c.values, min_c.idx)
        ff_cond = grouped(thr, lambda t: t.ffall_acc_m_s2, lambda t: _freefall_cond(prep, t))
        freefall = grouped(
            thr,
            lambda t: (t.ffall_acc_m_s2, t.ffall_us),
            lambda t: rise(_pick(ff_cond, thr, t), prep.t_us, t.ffall_us, False),
        )
    min8 = None
    if pf.min_thrust_8s_hysteresis:
        min8 = Column(rise(minimal.values, prep.t_us, MIN_THRUST_HOLD_US, False), minimal.idx)
    feats = Features(
        vert_narrow=vert_n,
        vert_wide=vert_w,
        horiz=horiz,
        rot_narrow=rot_n,
        rot_wide=rot_w,
        in_descend=in_desc,
        low=low,
        minimal=minimal,
        hover=hover,
        low_ceiling=low_c,
        min_ceiling=min_c,
        freefall=freefall,
        min8=min8,
    )
    return feats, thr


def _vertical(prep: Prepared, thr: Sequence[McThresholds]) -> tuple[Column, Column]:
    """Vertical movement without and with the x2.5 widening."""
    rule = prep.profile.vertical_rule

    def moving(limit: np.float32, widened: bool) -> BoolArray:
        if rule == "z_deriv_fallback":
            by_vz = prep.v_z_valid & (prep.abs_vz < limit)
            still = by_vz | (prep.z_valid & (prep.abs_zd < limit))
            return np.asarray(~(prep.lpos & still))
        if rule == "seed":
            signal = prep.abs_vz if widened else prep.abs_zd
            return np.asarray(prep.v_z_valid & (signal > limit))
        return np.asarray(~(prep.lpos & prep.v_z_valid) | (prep.abs_vz > limit))

    def narrow_limit(t: McThresholds) -> np.float32:
        if rule == "land_speed":
            return min(F32(_land_speed_threshold(t) * F32(0.5)), t.z_vel_m_s)
        if rule == "seed":
            lst = _land_speed_threshold(t)
            return F32(F32(0.5) * lst) if F32(lst * F32(0.5)) < t.z_vel_m_s else t.z_vel_m_s
        return t.z_vel_m_s

    narrow = grouped(thr, narrow_limit, lambda t: moving(narrow_limit(t), False))
    wide = grouped(thr, lambda t: t.z_vel_m_s, lambda t: moving(F32(t.z_vel_m_s * WIDEN), True))
    return narrow, wide


def _descent_key(pf: MulticopterProfile) -> Callable[[McThresholds], Hashable]:
    if pf.descent_rule == "z_vel":
        return lambda t: t.z_vel_m_s
    if pf.descent_rule == "fixed":
        return lambda t: 0
    return lambda t: t.land_speed_m_s


def _descending(prep: Prepared, t: McThresholds) -> BoolArray:
    """``in_descend`` (climb-rate control and a descent setpoint; NaN setpoints never)."""
    pf, sp = prep.profile, prep.vz_sp
    if pf.descent_rule == "z_vel":
        hit = sp >= F32(F32(1.1) * t.z_vel_m_s)
    elif pf.descent_rule == "fixed":
        hit = sp > F32(pf.descent_vz_fixed_m_s)
    else:
        hit = sp >= _land_speed_threshold(t)
    if pf.descent_rule == "seed":  # the local position's vz must be finite, not the setpoint
        return np.asarray(prep.climb & prep.sp_fresh & prep.vz_finite & hit)
    return np.asarray(prep.climb & np.isfinite(sp) & hit)


def _hte_key(t: McThresholds) -> Hashable:
    return (t.use_hte, t.thr_hover)


def _hte_used(prep: Prepared, t: McThresholds) -> BoolArray:
    """Rows where a valid hover-thrust estimate is read (MPC_USE_HTE and a valid message)."""
    if prep.profile.hte_rule == "none" or not t.use_hte:
        return np.zeros(prep.t_us.shape, np.bool_)
    return prep.hte_valid


def _hover(prep: Prepared, t: McThresholds) -> F32Array:
    """The hover thrust in use: the last valid estimate, MPC_THR_HOVER before the first."""
    used = _hte_used(prep, t)
    j = last_index(used)
    return np.where(j >= 0, prep.hte_hover[np.maximum(j, 0)], t.thr_hover).astype(np.float32)


def _hte_valid(prep: Prepared, t: McThresholds) -> BoolArray:
    """``_hover_thrust_estimate_valid`` as the low-thrust factor sees it."""
    rule = prep.profile.hte_rule
    if rule != "recent" and (rule == "none" or not t.use_hte):
        return np.zeros(prep.t_us.shape, np.bool_)
    if rule == "last_message":
        return np.asarray(prep.hte_valid)
    used = _hte_used(prep, t)
    j = last_index(used)
    last_valid = np.where(j >= 0, prep.hte_t_us[np.maximum(j, 0)], 0)
    valid_now = (prep.t_us - last_valid) < FRESH_US
    desc = _descending(prep, t)
    prev_desc = np.concatenate(([False], desc[:-1]))
    take = last_index(~prev_desc | valid_now)  # row 0 always takes (in_descend starts False)
    return np.asarray(valid_now[take])


def _freefall_cond(prep: Prepared, t: McThresholds) -> BoolArray:
    if prep.profile.freefall_params and not (F32(0.1) <= t.ffall_acc_m_s2 <= F32(10.0)):
        return np.zeros(prep.t_us.shape, np.bool_)
    return np.asarray(prep.acc < t.ffall_acc_m_s2)


def min_thrust_timer(prep: Prepared, minimal: BoolArray, armed: BoolArray) -> BoolArray:
    """``_min_thrust_start`` held > 8 s, updated only on armed rows (<= v1.13)."""
    start = active_run_start(armed, minimal, prep.t_us)
    t = prep.t_us.reshape((-1,) + (1,) * (armed.ndim - 1))
    return np.asarray((start > 0) & (t - start > MIN_THRUST_HOLD_US))


def stage_delays(thr: Sequence[McThresholds]) -> tuple[IntArray, IntArray]:
    """(factor-1, factor-3) trigger times ``(P, 3)`` per point: ground contact, maybe landed,
    landed."""
    d1 = np.array([t.stage_us[1] for t in thr], dtype=np.int64).reshape(-1, 3)
    d3 = np.array([t.stage_us[3] for t in thr], dtype=np.int64).reshape(-1, 3)
    return d1, d3
