"""The fast grid form, part 2: auto-disarm from each point's landed runs
(docs/autodisarm-and-launch.md), and the patch after a final disarm (see
:mod:`fwland.detector.fast`).

Auto-disarm is computed from each point's landed runs (a handful of events), not per cycle
(:func:`first_disarm`, :func:`first_preflight_disarm`, :func:`disarm_sequence`). A disarm with no
later re-arm is patched exactly (:func:`patch_after_disarm`: from the next cycle the detector is
disarmed, raw True, filters frozen); :func:`latch` and :func:`rearm_follows` tell the solver
whether a point's own outputs contradict the armed state it assumed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fwland.core.arrays import BoolArray, FloatArray, IntArray
from fwland.core.params import ParamSet
from fwland.detector.commander import arming_start_index
from fwland.detector.fast_landed import Prepared
from fwland.detector.hysteresis import seconds_to_us_array
from fwland.detector.model import point_column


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
    (default -1), -1: none (docs/autodisarm-and-launch.md).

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
    delay = seconds_to_us_array(cdl)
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
    """First COM_DISARM_PRFLT disarm per point after ``after[p]`` (-1: none),
    docs/autodisarm-and-launch.md.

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
    delay = np.where(prflt_s > 0, seconds_to_us_array(prflt_s), 0)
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


def patch_after_disarm(chunk: GridChunk, kd: IntArray, t_us: IntArray, trig_us: IntArray) -> None:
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


def disarm_sequence(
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
    cdl = point_column(pts, "COM_DISARM_LAND")
    prflt = point_column(pts, "COM_DISARM_PRFLT")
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


def latch(armed_raw: BoolArray, disarms: IntArray) -> BoolArray:
    """The armed state the detector sees given the armed input and auto-disarm cycles: each
    disarm holds it False until the input goes False (docs/autodisarm-and-launch.md)."""
    out = armed_raw.copy()
    for k in disarms.tolist():
        off = np.flatnonzero(~armed_raw[k + 1 :])
        out[k + 1 : k + 1 + int(off[0]) if off.size else None] = False
    return out


def rearm_follows(armed: BoolArray, kd: IntArray) -> BoolArray:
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
