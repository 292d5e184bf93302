"""The fast grid form, part 1: parameter-free filters once per trace, then raw landed and the
landed hysteresis for every point of a grid (see :mod:`fwland.detector.fast`).

1. The five filters have no parameters. They are run once per trace with the gate "armed
   input, fresh local position, no clamp", with exact float32 rounding (:func:`filter_pass`:
   float32 ``lfilter`` over the stretches of plain updates, :func:`filter_pass_loop` the
   cycle-by-cycle form it equals).
2. Rows (cycles) are classified against the whole grid: *uniform true* (gate closed, or every
   filter below the smallest threshold of its parameter), *uniform false* (some filter at or
   above its largest threshold, or NaN) and *ambiguous*. Only ambiguous rows are compared
   point by point.
3. The landed hysteresis is "the last raw-False row before k lies before the row from which
   the trigger time has elapsed"; the last uniform-false row is shared, the last ambiguous
   False row per point is accumulated over the ambiguous rows only (:func:`raw_and_landed`).
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.signal import lfilter

from fwland.core.arrays import BoolArray, FloatArray, IntArray
from fwland.core.params import ParamSet
from fwland.core.profiles import Profile
from fwland.detector import model as m
from fwland.detector.hysteresis import (
    earliest_elapsed_index,
    seconds_to_us,
    seconds_to_us_array,
)
from fwland.detector.inputs import ATTITUDE_COLUMNS, DetectorInputs

Filters = tuple[npt.NDArray[np.float32], ...]


@dataclass(frozen=True)
class Prepared:
    """Parameter-free per-cycle quantities for one trace and profile (shapes ``(n,)``)."""

    profile: Profile
    t_us: npt.NDArray[np.int64]
    armed_in: BoolArray  # the armed state the detector is assumed to see
    armed_raw: BoolArray  # the armed input column
    fresh: BoolArray  # local position fresh
    clamp_in: BoolArray  # launch_waiting | runway_clamp, where the profile has the clamp
    clamp: BoolArray  # rows where the clamp is assumed to hold (clamp_in and landed before)
    xy_reset: BoolArray  # F_xy := 0
    as_invalid: BoolArray  # F_as := 0, 0.7 factor
    rot_check: BoolArray  # both speeds invalid
    acc_update: BoolArray  # F_acc steps (px4-main: an attitude has been received)
    b_u: tuple[FloatArray, ...]  # f32(b * u) per filter, as float64, filter order xy z as acc rot


def earth_horizontal_accel(
    q: tuple[npt.NDArray[np.float32], ...],
    ax: npt.NDArray[np.float32],
    ay: npt.NDArray[np.float32],
    az: npt.NDArray[np.float32],
) -> npt.NDArray[np.float32]:
    """px4-main's F_acc input for every row: ``|(q * [0, a] * q^-1 + (0, 0, g)).xy()|`` in float32.

    Element-wise float32 numpy operations in the order of
    :func:`fwland.detector.reference.earth_horizontal_accel` (``matrix::Quaternion``), so each
    row is bit-identical to the reference.
    """
    f32 = np.float32
    q0, q1, q2, q3 = q
    zero = np.zeros_like(ax)
    # p = q * (0, a)
    p0 = q0 * zero - q1 * ax - q2 * ay - q3 * az
    p1 = q1 * zero + q0 * ax - q3 * ay + q2 * az
    p2 = q2 * zero + q3 * ax + q0 * ay - q1 * az
    p3 = q3 * zero - q2 * ax + q1 * ay + q0 * az
    n = zero + q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    i0, i1, i2, i3 = q0 / n, -q1 / n, -q2 / n, -q3 / n
    # r = p * q^-1, x and y only
    r1 = p1 * i0 + p0 * i1 - p3 * i2 + p2 * i3
    r2 = p2 * i0 + p3 * i1 + p0 * i2 - p1 * i3
    e_n, e_e = r1 + f32(0), r2 + f32(0)
    return np.asarray(np.sqrt(zero + e_n * e_n + e_e * e_e), dtype=f32)


def prepare(inputs: DetectorInputs, profile: Profile) -> Prepared:
    f32 = np.float32
    with np.errstate(all="ignore"):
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
        if profile.gravity_compensated_accel:
            q = tuple(getattr(inputs, c).astype(f32) for c in ATTITUDE_COLUMNS)
            acc_hor = earth_horizontal_accel(q, ax, ay, inputs.az_m_s2.astype(f32))
        else:
            acc_hor = np.sqrt(ax * ax + ay * ay)
        b_u = (
            m.B_XY * np.sqrt(vx * vx + vy * vy),
            m.B_Z * np.abs(vz),
            m.B_AS * tas,
            m.B_ACC * acc_hor,
            m.B_ROT * np.sqrt(wx * wx + wy * wy + wz * wz),
        )
        age_us = np.round(inputs.lpos_age_s * 1e6)
        fresh = np.isfinite(age_us) & (age_us < seconds_to_us(profile.lpos_timeout_s))
    n = inputs.n
    no = np.zeros(n, dtype=np.bool_)
    as_invalid = ~(inputs.airspeed_valid & np.isfinite(tas)) if profile.airspeed_validity else no
    clamp = (inputs.launch_waiting | inputs.runway_clamp) if profile.launch_clamp else no
    return Prepared(
        profile=profile,
        t_us=np.round(inputs.t_s * 1e6).astype(np.int64),
        armed_in=np.asarray(inputs.armed),
        armed_raw=np.asarray(inputs.armed),
        fresh=np.asarray(fresh),
        clamp_in=clamp,
        clamp=clamp,
        xy_reset=~inputs.v_xy_valid if profile.vxy_validity else no,
        as_invalid=as_invalid,
        rot_check=(as_invalid & ~inputs.v_xy_valid) if profile.rotation_check else no,
        acc_update=(
            np.asarray(inputs.q_received)
            if profile.gravity_compensated_accel
            else np.ones(n, dtype=np.bool_)
        ),
        b_u=tuple(np.asarray(b, dtype=np.float64) for b in b_u),
    )


def filter_pass(prep: Prepared, gate: BoolArray) -> tuple[npt.NDArray[np.float32], ...]:
    """The five filters over the trace, updated where ``gate`` (else frozen). ``(n,)`` each.

    Each filter is ``y = fl32(fl32(a * y) + b_k)`` (PX4's ``AlphaFilter`` in float32) where it
    updates, reset to 0 or held elsewhere. Runs of plain updates (finite input, no reset) go
    through ``scipy.signal.lfilter`` in float32, which performs exactly these two roundings
    per step (its state is ``fl32(0 * b + a * y)``, and adding an exact 0 changes nothing), so
    the result equals the reference bit for bit; the cycles between runs (held, reset, a
    non-finite input) are stepped one at a time. Where a guarded filter overflows inside a run
    (the reference then holds its value), the whole pass falls back to :func:`filter_pass_loop`.
    """
    n = gate.shape[0]
    g = np.asarray(gate, dtype=np.bool_)
    b32 = tuple(np.asarray(b, dtype=np.float32) for b in prep.b_u)
    acc = g & np.asarray(prep.acc_update, dtype=np.bool_)
    specs = (  # (a, input, updates, resets, guarded: a non-finite result holds the value)
        (m.A_XY, b32[0], g, prep.xy_reset, True),
        (m.A_Z, b32[1], g, None, True),
        (m.A_AS, b32[2], g, prep.as_invalid, False),
        (m.A_ACC, b32[3], acc, None, False),
        (m.A_ROT, b32[4], g, None, True),
    )
    out = []
    for a, b, upd, reset, guarded in specs:
        with np.errstate(all="ignore"):  # NaN and inf inputs step as the firmware's floats do
            y = _recurrence(np.float32(a), b, upd, reset, guarded, n)
        if y is None:
            return filter_pass_loop(prep, gate)
        out.append(y)
    return tuple(out)


def _recurrence(
    a: np.float32,
    b: npt.NDArray[np.float32],
    update: BoolArray,
    reset: BoolArray | None,
    guarded: bool,
    n: int,
) -> npt.NDArray[np.float32] | None:
    """One filter of :func:`filter_pass` (None: a guarded run overflowed)."""
    f32 = np.float32
    finite = np.isfinite(b)
    resets = update & reset if reset is not None else np.zeros(n, dtype=np.bool_)
    plain = update & finite & ~resets
    # cycles outside the runs that change the value: a reset, or an unguarded non-finite step
    events = resets | (update & ~finite & ~resets) if not guarded else resets
    out = np.empty(n, dtype=f32)
    y = f32(0.0)
    edges = np.flatnonzero(np.diff(plain.astype(np.int8), prepend=np.int8(0), append=np.int8(0)))
    lo = 0
    num, den = np.ones(1, dtype=f32), np.array([1.0, -a], dtype=f32)
    for s, e in zip(edges[0::2].tolist(), edges[1::2].tolist(), strict=True):
        y = _between(out, y, lo, s, events, resets, b, a)
        run, _ = lfilter(num, den, b[s:e], zi=np.array([a * y], dtype=f32))
        if guarded and not np.isfinite(run).all():
            return None
        out[s:e] = run
        y = f32(run[-1])
        lo = e
    _between(out, y, lo, n, events, resets, b, a)
    return out


def _between(
    out: npt.NDArray[np.float32],
    y: np.float32,
    lo: int,
    hi: int,
    events: BoolArray,
    resets: BoolArray,
    b: npt.NDArray[np.float32],
    a: np.float32,
) -> np.float32:
    """Fill ``out[lo:hi]`` (no plain update there): held, but 0 from a reset and one exact
    float32 step at an unguarded non-finite input. Returns the value at ``hi - 1``."""
    pos = lo
    for k in (np.flatnonzero(events[lo:hi]) + lo).tolist():
        out[pos:k] = y
        y = np.float32(0.0) if resets[k] else np.float32(a * y) + b[k]
        out[k] = y
        pos = k + 1
    out[pos:hi] = y
    return y


def filter_pass_loop(prep: Prepared, gate: BoolArray) -> tuple[npt.NDArray[np.float32], ...]:
    """:func:`filter_pass` one cycle at a time (its fallback, and the form it is tested against).

    Exact float32: each product/sum is computed in float64 and rounded to float32 through a
    one-element ``array('f')``. A float32*float32 product is exact in float64, and rounding a
    float64 sum or square root of float32 operands to float32 equals the float32 operation
    (53 >= 2*24 + 2), so this matches the reference bit for bit.
    """
    n = gate.shape[0]
    r = array("f", [0.0])
    axy, az, aas, aacc, arot = (float(a) for a in (m.A_XY, m.A_Z, m.A_AS, m.A_ACC, m.A_ROT))
    bxy, bz, bas, bacc, brot = (b.tolist() for b in prep.b_u)
    xy_reset, as_reset = prep.xy_reset.tolist(), prep.as_invalid.tolist()
    acc_update = prep.acc_update.tolist()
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
            if acc_update[k]:
                r[0] = aacc * facc
                r[0] = r[0] + bacc[k]
                facc = r[0]
            r[0] = arot * frot
            r[0] = r[0] + brot[k]
            if isfinite(r[0]):
                frot = r[0]
        oxy[k], oz[k], oas[k], oacc[k], orot[k] = fxy, fz, fas, facc, frot
    return tuple(np.frombuffer(o, dtype=np.float32) for o in out)


def thresholds(points: Sequence[ParamSet]) -> dict[str, npt.NDArray[np.float32]]:
    """Per-point float32 thresholds, shape ``(P,)`` each."""
    prof = points[0].profile_data

    def col(name: str) -> npt.NDArray[np.float32]:
        return m.point_column(points, name).astype(np.float32)

    vxy = col("LNDFW_VEL_XY_MAX")
    rot = m.point_column(points, "LNDFW_ROT_MAX", math.inf).astype(np.float32)
    return {
        "as": col("LNDFW_AIRSPD_MAX"),
        "acc": col("LNDFW_XYACC_MAX"),
        "xy": vxy,
        "xy_inv": vxy * m.F32(prof.invalid_airspeed_vxy_factor),
        "z": col("LNDFW_VEL_Z_MAX"),
        "rot": rot * m.DEG_TO_RAD_F32,
    }


def _row_classes(
    prep: Prepared, filt: Filters, gate: BoolArray, thr: dict[str, npt.NDArray[np.float32]]
) -> tuple[BoolArray, BoolArray]:
    """(uniform_true, uniform_false) rows ``(n,)`` for the whole set of points."""
    fxy, fz, fas, facc, frot = filt
    inv, rc = prep.as_invalid, prep.rot_check
    lo = {k: v.min() for k, v in thr.items()}
    hi = {k: v.max() for k, v in thr.items()}
    lo_xy = np.where(inv, lo["xy_inv"], lo["xy"])
    hi_xy = np.where(inv, hi["xy_inv"], hi["xy"])
    all_true = (fas < lo["as"]) & (facc < lo["acc"]) & (fz < lo["z"]) & (fxy < lo_xy)
    all_true &= ~rc | (frot < lo["rot"])
    any_false = ~(fas < hi["as"]) | ~(facc < hi["acc"]) | ~(fz < hi["z"]) | ~(fxy < hi_xy)
    any_false |= rc & ~(frot < hi["rot"])
    return ~gate | all_true, gate & any_false


def _raw_rows(
    prep: Prepared, filt: Filters, rows: IntArray, thr: dict[str, npt.NDArray[np.float32]]
) -> BoolArray:
    """Raw landed ``(m, P)`` on the (gate-open) ``rows``, point by point (docs/detector.md step
    6)."""
    fxy, fz, fas, facc, frot = (f[rows][:, None] for f in filt)
    t = {k: v[None, :] for k, v in thr.items()}
    raw = (fas < t["as"]) & (facc < t["acc"]) & (fz < t["z"])
    raw &= fxy < np.where(prep.as_invalid[rows][:, None], t["xy_inv"], t["xy"])
    rc = np.flatnonzero(prep.rot_check[rows])
    if rc.size:
        raw[rc] &= frot[rc] < t["rot"]
    return raw


#: Constant stretches at least this long are compared by broadcasting, shorter ones gathered.
_SEGMENT_MIN = 16


def _fill_landed(
    landed: BoolArray, last_af: IntArray, pos: IntArray, e: IntArray, ok: BoolArray
) -> None:
    """``landed[k] = last_af[pos[k]] < e[k]`` on rows ``ok`` (elsewhere left False).

    ``pos`` is constant over long stretches (no ambiguous row in between), where the row of
    ``last_af`` is broadcast instead of gathered.
    """
    if ok.size == 0:
        return
    key = np.where(ok, pos, -1)
    edges = np.flatnonzero(np.diff(key)) + 1
    starts = np.concatenate(([0], edges))
    ends = np.concatenate((edges, [key.size]))
    keep = key[starts] >= 0
    starts, ends = starts[keep], ends[keep]
    long = (ends - starts) >= _SEGMENT_MIN
    for a, b in zip(starts[long].tolist(), ends[long].tolist(), strict=True):
        np.less(last_af[pos[a]][None, :], e[a:b][:, None], out=landed[a:b])
    short = [np.arange(a, b) for a, b in zip(starts[~long], ends[~long], strict=True)]
    if short:
        ks = np.concatenate(short)
        landed[ks] = last_af[pos[ks]] < e[ks][:, None]


def raw_and_landed(
    prep: Prepared, filt: Filters, gate: BoolArray, pts: Sequence[ParamSet]
) -> tuple[BoolArray, BoolArray]:
    """Raw landed and the landed hysteresis output, both ``(n, P)``."""
    n, p = gate.shape[0], len(pts)
    thr = thresholds(pts)
    uniform_true, uniform_false = _row_classes(prep, filt, gate, thr)
    rows = np.flatnonzero(~uniform_true & ~uniform_false)
    raw_amb = _raw_rows(prep, filt, rows, thr)
    raw = np.zeros((n, p), dtype=np.bool_)
    raw[np.flatnonzero(uniform_true)] = True  # whole-row writes
    raw[rows] = raw_amb
    idx = np.arange(n, dtype=np.int64)
    last_uf = np.maximum.accumulate(np.where(uniform_false, idx, -1))
    last_af = np.full((rows.size + 1, p), -1, dtype=np.int64)  # row 0: no ambiguous row yet
    if rows.size:
        np.maximum.accumulate(np.where(raw_amb, -1, rows[:, None]), axis=0, out=last_af[1:])
    pos = np.searchsorted(rows, idx, side="right")  # 1 + index of the last ambiguous row <= k
    trig_us = seconds_to_us_array(m.point_column(pts, m.TRIGGER_TIME))
    groups = np.unique(trig_us)
    landed = np.zeros((n, p), dtype=np.bool_)
    for d in groups:
        e = earliest_elapsed_index(prep.t_us, int(d))
        ok = last_uf < e  # else a uniform False is too recent for every point
        if groups.size == 1:
            _fill_landed(landed, last_af, pos, e, ok)
        else:
            sel = np.flatnonzero(trig_us == d)
            part = np.zeros((n, sel.size), dtype=np.bool_)
            _fill_landed(part, last_af[:, sel], pos, e, ok)
            landed[:, sel] = part
    return raw, landed
