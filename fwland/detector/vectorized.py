"""The fast form of the fixed-wing detector: one trace, many parameter points (SPEC 2-3).

Used through :func:`fwland.detector.fixedwing.run_grid` / ``run_fast``; proven equal to
:func:`~fwland.detector.fixedwing.run_reference` by property tests.

How it stays exact and cheap:

1. The five filters have no parameters. They are run once per trace with the gate "armed
   input, fresh local position, no clamp" in a tight loop with exact float32 rounding.
2. Rows (cycles) are classified against the whole grid: *uniform true* (gate closed, or every
   filter below the smallest threshold of its parameter), *uniform false* (some filter at or
   above its largest threshold, or NaN) and *ambiguous*. Only ambiguous rows are compared
   point by point.
3. The landed hysteresis is "the last raw-False row before k lies before the row from which
   the trigger time has elapsed"; the last uniform-false row is shared, the last ambiguous
   False row per point is accumulated over the ambiguous rows only.
4. Auto-disarm is computed from each point's landed runs (a handful of events), not per cycle.
5. Feedback: an auto-disarm freezes the filters until re-arm, and the clamp only holds while
   landed. A disarm with no later re-arm is patched exactly (from the next cycle the
   detector is disarmed: raw True, filters frozen). Points whose own outputs contradict the
   assumed armed state or clamp rows (re-arm after a disarm, clamp meeting landed False) get
   another pass with the assumption derived from their outputs (:func:`_solve`); each pass
   is right further into the trace, and the reference is the last resort.

Arrays are ``(n, P)``, C order: one row per cycle, so the common row operations (broadcast
fills, row gathers, the landed-run diff) are contiguous.
"""

from __future__ import annotations

import dataclasses
import math
from array import array
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fwland.core.params import ParamSet
from fwland.core.profiles import Profile
from fwland.detector.commander import arming_start_index
from fwland.detector.fixedwing import (
    A_ACC,
    A_AS,
    A_ROT,
    A_XY,
    A_Z,
    B_ACC,
    B_AS,
    B_ROT,
    B_XY,
    B_Z,
    DEG_TO_RAD_F32,
    FILTER_COLUMNS,
    DetectorOutput,
    GridOutput,
    run_reference,
    trigger_time_s,
)
from fwland.detector.hysteresis import earliest_elapsed_index, seconds_to_us
from fwland.detector.inputs import DetectorInputs

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]
F32 = np.float32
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
    b_u: tuple[FloatArray, ...]  # f32(b * u) per filter, as float64, filter order xy z as acc rot


def prepare(inputs: DetectorInputs, profile: Profile) -> Prepared:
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
        b_u=tuple(np.asarray(b, dtype=np.float64) for b in b_u),
    )


def filter_pass(prep: Prepared, gate: BoolArray) -> tuple[npt.NDArray[np.float32], ...]:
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


def thresholds(points: Sequence[ParamSet]) -> dict[str, npt.NDArray[np.float32]]:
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
    """Raw landed ``(m, P)`` on the (gate-open) ``rows``, point by point (SPEC 2.2 step 6)."""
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
    trig_us = np.array([seconds_to_us(trigger_time_s(q)) for q in pts], dtype=np.int64)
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


@dataclass(frozen=True)
class _Runs:
    """Landed runs of every point: run i of point ``p[i]`` is True on ``[start[i], end[i])``."""

    p: IntArray
    start: IntArray
    end: IntArray
    prev_fall: IntArray  # cycle of the landed True -> False before the run, -1 if none


def landed_runs(landed: BoolArray) -> _Runs:
    """Runs of True in each column of ``landed`` ``(n, P)``, sorted by point then time."""
    n, p = landed.shape
    if n == 0:
        empty = np.zeros(0, dtype=np.int64)
        return _Runs(empty, empty, empty, empty)
    change = np.flatnonzero(landed[1:] != landed[:-1])
    ck, cp = np.divmod(change, p)
    ck = ck + 1
    rising = landed[ck, cp]
    first = np.flatnonzero(landed[0])
    last = np.flatnonzero(landed[-1])
    sp = np.concatenate((first, cp[rising]))
    sk = np.concatenate((np.zeros(first.size, dtype=np.int64), ck[rising]))
    ep = np.concatenate((cp[~rising], last))
    ek = np.concatenate((ck[~rising], np.full(last.size, n, dtype=np.int64)))
    so, eo = np.lexsort((sk, sp)), np.lexsort((ek, ep))
    sp, sk, ek = sp[so], sk[so], ek[eo]
    prev = np.full(sp.size, -1, dtype=np.int64)
    if sp.size:
        same = np.concatenate(([False], sp[1:] == sp[:-1]))
        prev[same] = ek[:-1][same[1:]]
        # first run of a point that starts later: landed fell at cycle 0 (boot state True)
        prev[~same & (sk > 0)] = 0
    return _Runs(sp, sk, ek, prev)


def first_disarm(
    runs: _Runs,
    armed: BoolArray,
    t_us: IntArray,
    disarm_land_s: FloatArray,
    n_points: int,
    after: IntArray | None = None,
) -> IntArray:
    """First landing auto-disarm (COM_DISARM_LAND) cycle per point after ``after[p]``
    (default -1), -1: none (SPEC 3).

    A landed run starting at ``s`` while armed can disarm only if the landed True -> False
    before it (a takeoff) happened in the same armed period; it fires at the first cycle
    ``COM_DISARM_LAND`` after ``s``, if the run and the armed period last that long. (The
    disarm hysteresis is idle from arming to the takeoff, and is fed False at the takeoff.)
    """
    n = armed.shape[0]
    out = np.full(n_points, -1, dtype=np.int64)
    if runs.p.size == 0:
        return out
    arm_start = arming_start_index(armed)
    nxt_off = np.where(~armed, np.arange(n), n)
    arm_end = np.minimum.accumulate(nxt_off[::-1])[::-1]  # first disarmed cycle >= k
    s = runs.start
    cdl = disarm_land_s[runs.p]
    on = (cdl.astype(np.float32) > 0) & armed[s] & (runs.prev_fall >= 0)
    on &= runs.prev_fall >= arm_start[s]
    delay = np.array([seconds_to_us(c) for c in cdl], dtype=np.int64)
    kd = np.searchsorted(t_us, t_us[s] + delay, side="left")
    fire = on & (kd < np.minimum(runs.end, arm_end[s]))
    if after is not None:
        fire &= kd > after[runs.p]
    if np.any(fire):
        fp, fk = runs.p[fire], kd[fire]
        order = np.lexsort((fk, fp))
        fp, fk = fp[order], fk[order]
        head = np.concatenate(([True], fp[1:] != fp[:-1]))
        out[fp[head]] = fk[head]
    return out


def first_preflight_disarm(
    runs: _Runs,
    landed_first: BoolArray,
    armed: BoolArray,
    t_us: IntArray,
    prflt_s: FloatArray,
    after: IntArray,
) -> IntArray:
    """First COM_DISARM_PRFLT disarm per point after ``after[p]`` (-1: none), SPEC 3.

    From each arming edge ``a0`` the hysteresis is fed True with delay COM_DISARM_PRFLT until
    the first takeoff; it fires at the first cycle ``COM_DISARM_PRFLT`` after ``a0`` if that
    comes before the takeoff and before the vehicle is disarmed. A takeoff (cycle ``x``) with
    COM_DISARM_LAND > 0 feeds the hysteresis False, so the landing rule starts afresh; with
    COM_DISARM_LAND <= 0 nothing feeds it after the takeoff.
    """
    n, p = armed.shape[0], prflt_s.shape[0]
    out = np.full(p, -1, dtype=np.int64)
    on = prflt_s.astype(np.float32) > 0
    if n == 0 or not on.any():
        return out
    fell = runs.end < n  # run ends are landed True -> False cycles
    boot = np.flatnonzero(~landed_first)  # landed False at cycle 0: fell from the boot state
    stride = n + 1
    keys = np.sort(
        np.concatenate((runs.p[fell] * stride + runs.end[fell], boot * stride)).astype(np.int64)
    )
    base = np.arange(p, dtype=np.int64) * stride
    delay = np.array([seconds_to_us(v) if v > 0 else 0 for v in prflt_s], dtype=np.int64)
    prev = np.concatenate(([False], armed[:-1]))
    nxt_off = np.where(~armed, np.arange(n), n)
    arm_end = np.minimum.accumulate(nxt_off[::-1])[::-1]
    for a0 in np.flatnonzero(armed & ~prev).tolist():
        i = np.searchsorted(keys, base + a0)
        nxt = keys[np.minimum(i, keys.size - 1)] if keys.size else np.full(p, -1)
        has = (i < keys.size) & (nxt < base + stride)
        first_takeoff = np.where(has, nxt - base, n)
        kp = np.searchsorted(t_us, t_us[a0] + delay, side="left")
        fire = on & (out < 0) & (kp < np.minimum(arm_end[a0], first_takeoff)) & (kp > after)
        out[fire] = kp[fire]
    return out


@dataclass(frozen=True)
class GridChunk:
    """Outputs ``(n, P)`` for a chunk of points and which points are exact."""

    landed: BoolArray
    raw: BoolArray
    disarm: BoolArray
    armed: BoolArray
    exact: BoolArray  # (P,)
    next_armed: dict[int, BoolArray]  # point -> armed state to assume next (armed was wrong)
    clamp_bad: BoolArray  # (P,): the assumed clamp rows were wrong: another pass


def _patch_after_disarm(chunk: GridChunk, kd: IntArray, t_us: IntArray, trig_us: IntArray) -> None:
    """Patch the cycles after a disarm at ``kd[p]`` (>= 0) that no re-arm follows.

    From the next cycle the detector is disarmed: raw True, filters frozen. A landing
    disarm fires while landed, so landed stays True; a pre-flight disarm can fire while
    landed is False, and then landed rises once the raw-True run has lasted the trigger time.
    """
    fired = np.flatnonzero(kd >= 0)
    if fired.size == 0:
        return
    n = t_us.shape[0]
    rise = np.zeros(kd.shape[0], dtype=np.int64)  # landed from this cycle on (after kd)
    for j in fired[~chunk.landed[kd[fired], fired]].tolist():
        falses = np.flatnonzero(~chunk.raw[: kd[j] + 1, j])
        start = int(falses[-1]) + 1 if falses.size else 0
        rise[j] = np.searchsorted(t_us, t_us[start] + trig_us[j], side="left") if start else 0
    k0 = int(kd[fired].min()) + 1
    after = (np.arange(k0, n)[:, None] > kd[None, :]) & (kd >= 0)[None, :]
    chunk.raw[k0:] |= after
    chunk.armed[k0:] &= ~after
    chunk.landed[k0:] |= after & (rise == 0)[None, :]
    for j in np.flatnonzero(rise > 0).tolist():  # pre-flight disarm while landed was False
        k1 = int(kd[j]) + 1
        chunk.landed[k1:, j] = np.arange(k1, n) >= rise[j]


def _disarm_sequence(
    prep: Prepared, landed: BoolArray, pts: Sequence[ParamSet]
) -> tuple[BoolArray, IntArray, IntArray]:
    """All auto-disarms ``(n, P)``, per point the first one the assumed armed state does not
    already encode (-1: none), and per point the number of encoded ones.

    ``prep.armed_in`` is the armed state the detector sees. A disarm at ``k`` is *encoded*
    when that state is False at ``k + 1`` (or ``k`` is the last cycle): the latch then
    changes nothing. The first disarm that is not encoded ends the search for that point.
    """
    n, p = landed.shape
    armed = prep.armed_in
    cdl = np.array([q["COM_DISARM_LAND"] for q in pts], dtype=np.float64)
    prflt = np.array([q["COM_DISARM_PRFLT"] for q in pts], dtype=np.float64)
    runs = landed_runs(landed)
    disarm = np.zeros((n, p), dtype=np.bool_)
    unencoded = np.full(p, -1, dtype=np.int64)
    n_encoded = np.zeros(p, dtype=np.int64)
    after = np.full(p, -1, dtype=np.int64)
    while n:
        kd = first_disarm(runs, armed, prep.t_us, cdl, p, after)
        kp = first_preflight_disarm(runs, landed[0], armed, prep.t_us, prflt, after)
        kd = np.where((kp >= 0) & ((kd < 0) | (kp < kd)), kp, kd)
        found = np.flatnonzero(kd >= 0)
        if found.size == 0:
            break
        disarm[kd[found], found] = True
        nxt = np.minimum(kd[found] + 1, n - 1)
        encoded = (kd[found] == n - 1) | ~armed[nxt]
        unencoded[found[~encoded]] = kd[found[~encoded]]
        n_encoded[found[encoded]] += 1
        after[found] = np.where(encoded, kd[found], n)  # keep looking only past encoded ones
        if not encoded.any():
            break
    return disarm, unencoded, n_encoded


def evaluate(prep: Prepared, filt: Filters, gate: BoolArray, pts: Sequence[ParamSet]) -> GridChunk:
    """Thresholds, hysteresis and auto-disarm for ``pts`` on filters computed with ``gate``.

    ``prep.armed_in`` and ``prep.clamp`` are the assumption of this pass (see :func:`_solve`).
    A point is exact when the armed state and clamp rows its own outputs imply agree with the
    assumption; otherwise ``next_armed`` / ``clamp_bad`` tell the next pass what to assume.
    """
    n, p = gate.shape[0], len(pts)
    raw, landed = raw_and_landed(prep, filt, gate, pts)
    disarm, kd, n_encoded = _disarm_sequence(prep, landed, pts)
    exact = np.ones(p, dtype=np.bool_)
    next_armed: dict[int, BoolArray] = {}
    first_pass = prep.armed_in is prep.armed_raw
    if first_pass:  # only a final disarm, no re-arm after it: nothing to check
        simple = (kd >= 0) & (n_encoded == 0) & ~_rearm_follows(prep.armed_raw, kd)
        todo = np.flatnonzero(((kd >= 0) | (n_encoded > 0)) & ~simple)
    else:
        todo = np.arange(p)
    for j in todo.tolist():
        if first_pass and n_encoded[j] == 0:
            derived = _latch(prep.armed_raw, np.array([kd[j]]))
        else:
            derived = _latch(prep.armed_raw, np.flatnonzero(disarm[:, j]))
            stop = int(kd[j]) + 1 if kd[j] >= 0 else n
            if np.array_equal(derived[:stop], prep.armed_in[:stop]) and not derived[stop:].any():
                continue
        exact[j] = False
        next_armed[j] = derived
    kd = np.where(exact, kd, -1)
    armed = np.ones((n, p), dtype=np.bool_)  # whole-row writes: much faster than broadcasting
    armed[np.flatnonzero(~prep.armed_in)] = False
    chunk = GridChunk(landed, raw, disarm, armed, exact, next_armed, np.zeros(p, dtype=np.bool_))
    trig_us = np.array([seconds_to_us(trigger_time_s(q)) for q in pts], dtype=np.int64)
    _patch_after_disarm(chunk, kd, prep.t_us, trig_us)
    rows = np.flatnonzero(prep.clamp_in & prep.armed_in & prep.fresh)
    if rows.size:  # the clamp holds only where landed was True the cycle before
        prev = np.ones((rows.size, p), dtype=np.bool_)
        nz = rows > 0
        prev[nz] = landed[rows[nz] - 1]
        limit = np.where(kd >= 0, kd, n - 1)
        wrong = (prev != prep.clamp[rows][:, None]) & (rows[:, None] <= limit[None, :])
        bad = wrong.any(axis=0)
        exact &= ~bad
        chunk.clamp_bad[:] = bad
    return chunk


def _latch(armed_raw: BoolArray, disarms: IntArray) -> BoolArray:
    """The armed state the detector sees given the armed input and auto-disarm cycles: each
    disarm holds it False until the input goes False (SPEC 3)."""
    out = armed_raw.copy()
    for k in disarms.tolist():
        off = np.flatnonzero(~armed_raw[k + 1 :])
        out[k + 1 : k + 1 + int(off[0]) if off.size else None] = False
    return out


def _rearm_follows(armed: BoolArray, kd: IntArray) -> BoolArray:
    """Per point: after the disarm at ``kd[p]`` (>= 0) the armed input goes False and later
    True again (a re-arm: the frozen filters would resume)."""
    n = armed.shape[0]
    if n == 0:
        return np.zeros(kd.shape, dtype=np.bool_)
    nxt_off = np.minimum.accumulate(np.where(~armed, np.arange(n), n)[::-1])[::-1]
    on = np.flatnonzero(armed)
    last_on = int(on[-1]) if on.size else -1
    off = nxt_off[np.clip(kd + 1, 0, n - 1)]
    return np.asarray((kd >= 0) & (kd + 1 < n) & (off < n) & (last_on > off))


#: Work on at most this many (cycle, point) cells at once.
CHUNK_CELLS = 32_000_000


def _check_points(points: Sequence[ParamSet]) -> tuple[ParamSet, ...]:
    pts = tuple(points)
    if not pts:
        raise ValueError("run_grid needs at least one parameter point")
    profiles = sorted({q.profile for q in pts})
    if len(profiles) != 1:
        raise ValueError(f"run_grid points must share one profile, got {profiles}")
    return pts


def _base_gate(prep: Prepared) -> BoolArray:
    return np.asarray(prep.armed_in & prep.fresh & ~prep.clamp)


#: Passes with re-encoded armed states before a point falls back to the reference.
MAX_PASSES = 6


OUTPUTS = ("landed", "raw", "disarm", "armed")


def _solve(
    inputs: DetectorInputs, pts: tuple[ParamSet, ...], keep_filters: bool = False
) -> tuple[dict[str, BoolArray], list[Filters | None]]:
    """Every point's outputs as ``(n, P)`` arrays (and, if asked, its filter states).

    Pass 1 assumes the armed input and a clamp that holds wherever it is requested. A point
    whose auto-disarm is followed by a re-arm, or whose clamp met landed False, is evaluated
    again with the assumption derived from this pass (disarm latched into the armed state,
    clamp rows where landed was True). Each pass is right at least one cycle further than the
    one before, so this converges; points unsolved after :data:`MAX_PASSES` run through the
    reference. Points sharing an assumption share one filter pass.
    """
    base = prepare(inputs, pts[0].profile_data)
    n, p = inputs.n, len(pts)
    out: dict[str, BoolArray] | None = None
    filters: list[Filters | None] = [None] * p
    done = np.zeros(p, dtype=np.bool_)
    todo: dict[bytes, tuple[BoolArray, BoolArray, list[int]]] = {
        b"": (base.armed_in, base.clamp, list(range(p)))
    }
    for _ in range(MAX_PASSES):
        nxt: dict[bytes, tuple[BoolArray, BoolArray, list[int]]] = {}
        for armed, clamp, idx in todo.values():
            prep = dataclasses.replace(base, armed_in=armed, clamp=clamp)
            gate = _base_gate(prep)
            filt = filter_pass(prep, gate)
            step = max(1, CHUNK_CELLS // max(n, 1))
            for c0 in range(0, len(idx), step):
                part = np.array(idx[c0 : c0 + step])
                chunk = evaluate(prep, filt, gate, [pts[j] for j in part])
                ok = np.flatnonzero(chunk.exact)
                out = _store(out, n, p, part, chunk, ok)
                done[part[ok]] = True
                if keep_filters:
                    for c in ok.tolist():
                        filters[part[c]] = _frozen(filt, armed, chunk.armed[:, c])
                for c in np.flatnonzero(~chunk.exact).tolist():
                    new_armed, new_clamp = _next_assumption(base, armed, clamp, chunk, c)
                    key = new_armed.tobytes() + new_clamp.tobytes()
                    nxt.setdefault(key, (new_armed, new_clamp, []))[2].append(int(part[c]))
        todo = nxt
        if not todo:
            break
    if out is None:
        out = {k: np.empty((n, p), dtype=np.bool_) for k in OUTPUTS}
    for j in np.flatnonzero(~done).tolist():
        ref = run_reference(inputs, pts[j])
        for k, name in zip(OUTPUTS, ("landed", "landed_raw", "disarm", "armed"), strict=True):
            out[k][:, j] = getattr(ref, name)
        filters[j] = tuple(getattr(ref, c).astype(np.float32) for c in FILTER_COLUMNS)
    return out, filters


def _store(
    out: dict[str, BoolArray] | None,
    n: int,
    p: int,
    part: IntArray,
    chunk: GridChunk,
    ok: IntArray,
) -> dict[str, BoolArray]:
    """Copy the exact columns ``ok`` of ``chunk`` (points ``part``) into ``out``."""
    if out is None and ok.size == part.size == p:  # one chunk solved everything: no copy
        return {k: getattr(chunk, k) for k in OUTPUTS}
    if out is None:
        out = {k: np.empty((n, p), dtype=np.bool_) for k in OUTPUTS}
    contiguous = ok.size == part.size and part[-1] - part[0] + 1 == part.size
    for k in OUTPUTS:
        if contiguous:
            out[k][:, part[0] : part[-1] + 1] = getattr(chunk, k)
        elif ok.size:
            out[k][:, part[ok]] = getattr(chunk, k)[:, ok]
    return out


def _next_assumption(
    base: Prepared, armed: BoolArray, clamp: BoolArray, chunk: GridChunk, c: int
) -> tuple[BoolArray, BoolArray]:
    """The armed state and clamp rows point ``c``'s own outputs imply (right up to the first
    cycle where this pass's assumption was wrong)."""
    new_armed = chunk.next_armed.get(c, armed)
    if new_armed is not armed and np.array_equal(new_armed, base.armed_raw):
        new_armed = base.armed_raw  # back to the input: the cheap first-pass checks apply
    new_clamp = clamp
    if chunk.clamp_bad[c]:
        new_clamp = base.clamp_in & np.concatenate(([True], chunk.landed[:-1, c]))
    return new_armed, new_clamp


def _frozen(filt: Filters, armed_pass: BoolArray, armed_out: BoolArray) -> Filters:
    """Filters held from a patched final disarm on (the pass assumed armed, the point is not)."""
    lost = np.flatnonzero(armed_pass & ~armed_out)
    if lost.size == 0:
        return filt
    k = int(lost[0])  # first disarmed cycle; the disarm fired at k - 1
    return tuple(np.concatenate((f[:k], np.repeat(f[k - 1], f.size - k))) for f in filt)


def run_grid(inputs: DetectorInputs, points: Sequence[ParamSet]) -> GridOutput:
    """See :func:`fwland.detector.fixedwing.run_grid`."""
    pts = _check_points(points)
    out, _ = _solve(inputs, pts)
    return GridOutput(pts, inputs.t_s, out["landed"], out["raw"], out["disarm"], out["armed"])


def run_single(inputs: DetectorInputs, params: ParamSet) -> DetectorOutput:
    """One point through the fast form, with the filter states (``fwland detect``)."""
    out, filters = _solve(inputs, (params,), keep_filters=True)
    filt = filters[0]
    assert filt is not None
    f64 = {c: f.astype(np.float64) for c, f in zip(FILTER_COLUMNS, filt, strict=True)}
    return DetectorOutput(
        t_s=inputs.t_s,
        landed=out["landed"][:, 0],
        landed_raw=out["raw"][:, 0],
        disarm=out["disarm"][:, 0],
        armed=out["armed"][:, 0],
        params=params,
        **f64,
    )
