"""The multicopter fast form, part 1: what does not depend on the feedback (see
:mod:`fwland.detector.mc_fast`).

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
    McStart,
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
    rotary: BoolArray  # not a VTOL in fixed-wing mode (the MC stage logic runs)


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
        rotary=np.asarray(inputs.rotary_wing),
    )


# --- array forms of the hysteresis, the timers and the commander -------------------------------
#
# Each works on rows [k0, k0 + w) of the trace ("a window") and takes what it needs from the
# rows before as a *carry* (one value per column, global row indices); with k0 = 0 and no carry
# it covers the whole trace from boot.

#: "No such row yet" for the start of a timer (larger than any row index).
PENDING = np.iinfo(np.int64).max


def elapsed_index(t_us: IntArray, delay_us: int) -> IntArray:
    """For each row k the last row j with ``t_us[j] + delay_us <= t_us[k]``, -1 when none."""
    return (np.searchsorted(t_us, t_us - np.int64(delay_us), side="right") - 1).astype(np.int64)


def last_index(mask: BoolArray, k0: int = 0, carry: IntArray | None = None) -> IntArray:
    """Global index of the last True at or before each row (-1 when none), rows ``k0...``;
    ``carry`` is that index for the rows before ``k0``."""
    n = mask.shape[0]
    idx = np.arange(k0, k0 + n, dtype=np.int64).reshape((n,) + (1,) * (mask.ndim - 1))
    marks = np.where(mask, idx, np.int64(-1))
    if carry is not None and n:
        marks[0] = np.maximum(marks[0], carry)
    return np.maximum.accumulate(marks, axis=0)


def next_index(mask: BoolArray) -> IntArray:
    """Local index of the first True at or after each row (``n`` when none), with one extra row
    ``n`` (= ``n``) so that ``next_index(m)[k + 1]`` is always defined."""
    n = mask.shape[0]
    idx = np.arange(n, dtype=np.int64).reshape((n,) + (1,) * (mask.ndim - 1))
    marks = np.where(mask, idx, np.int64(n))
    out = np.minimum.accumulate(marks[::-1], axis=0)[::-1]
    return np.concatenate((out, np.full((1, *mask.shape[1:]), n, dtype=np.int64)), axis=0)


class Timing:
    """Trace times and the range-sensor factor, with the elapsed-index arrays of every
    (factor-1, factor-3) delay pair computed once (:meth:`elapsed`)."""

    def __init__(self, t_us: IntArray, factor3: BoolArray) -> None:
        self.t_us = t_us
        self.factor3 = factor3
        self._use3 = bool(factor3.any())
        self._last1 = last_index(~factor3)
        self._last3 = last_index(factor3)
        self._cache: dict[tuple[int, int], IntArray] = {}

    def elapsed(self, d1: int, d3: int) -> IntArray:
        """Per row k: a run of True that started after row ``e[k]`` has not yet lasted its
        delay at k, one that started at or before ``e[k] + 1``... (see :func:`rise`)."""
        key = (d1, d3) if self._use3 else (d1, d1)
        out = self._cache.get(key)
        if out is None:
            e1 = elapsed_index(self.t_us, key[0])
            if self._use3:
                e3 = elapsed_index(self.t_us, key[1])
                last1, last3 = self._last1, self._last3
                out = np.maximum(
                    np.where(last1 >= 0, e1[np.maximum(last1, 0)], -1),
                    np.where(last3 >= 0, e3[np.maximum(last3, 0)], -1),
                )
            else:
                out = e1
            self._cache[key] = out
        return out


def rise(
    cond: BoolArray,
    timing: Timing,
    delay_us: int | Sequence[int] | IntArray,
    init: bool,
    delay3_us: int | Sequence[int] | IntArray | None = None,
    k0: int = 0,
    lf_carry: IntArray | None = None,
) -> tuple[BoolArray, IntArray]:
    """PX4's Hysteresis for a stage: True -> False at once, False -> True once ``cond`` has
    held for the delay; ``cond`` is ``(w,)`` or ``(w, P)`` (rows ``k0...``), ``delay_us`` one
    value or one per column, ``delay3_us`` the delay where the range factor 3 applies. Returns
    the states and the last-False index of ``cond`` (the carry of the next window).

    The state at k is True iff the current run of True (from row s) contains a row j with
    ``t_j >= t_s + delay_j`` (the delay in force at j), or the run is the initial one and the
    state starts True. Per delay value the last row of each factor up to k decides.
    """
    lf = last_index(~cond, k0, lf_carry)
    w = cond.shape[0]
    two_d = cond.ndim == 2
    p = cond.shape[1] if two_d else 1
    d1 = np.broadcast_to(np.asarray(delay_us, dtype=np.int64), (p,))
    d3 = d1 if delay3_us is None else np.broadcast_to(np.asarray(delay3_us, dtype=np.int64), (p,))
    out = np.empty(cond.shape, dtype=np.bool_)
    if np.all(d1 == d1[0]) and np.all(d3 == d3[0]):  # one delay pair: no grouping
        uniq, inverse = np.array([[d1[0], d3[0]]]), np.zeros(p, dtype=np.int64)
    else:
        pairs = np.stack((d1, d3), axis=1)
        uniq, inverse = np.unique(pairs, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
    for g, (a, b) in enumerate(uniq.tolist()):
        e = timing.elapsed(int(a), int(b))[k0 : k0 + w]
        if not two_d:
            out[:] = (lf < e) | (init & (lf < 0))
            continue
        cols = np.flatnonzero(inverse == g)
        sub = lf if uniq.shape[0] == 1 else lf[:, cols]
        res = sub < e[:, None]
        if init:
            res |= sub < 0
        if uniq.shape[0] == 1:
            out = res
        else:
            out[:, cols] = res
    return out, lf


def run_start(
    active: BoolArray,
    hit: BoolArray,
    t_us: IntArray,
    k0: int = 0,
    carry: tuple[IntArray, IntArray] | None = None,
) -> tuple[IntArray, IntArray, IntArray]:
    """PX4's ``if (!hit) start = 0; else if (start == 0) start = now;`` run only on ``active``
    rows, over rows ``k0...`` (``(w, P)``). Returns (the start time per row, -1 while unset;
    the carry (last reset row, start row or :data:`PENDING`) after the last row).

    The start is the first active row after the last active non-hit row; a start at t = 0
    leaves ``start`` unset (PX4's sentinel), so it moves to the next active row.
    """
    w = active.shape[0]
    shape = active.shape[1:]
    if carry is None:
        carry = (np.full(shape, -1, np.int64), np.full(shape, PENDING, np.int64))
    c_reset, c_start = carry
    reset = last_index(active & ~hit, k0, c_reset)
    nxt = next_index(active)  # local
    local_reset = reset - k0
    inside = local_reset >= 0
    after = np.take_along_axis(nxt, np.where(inside, local_reset + 1, 0), axis=0)
    start = np.where(after < w, after + k0, PENDING)
    start = np.where(inside | (c_start == PENDING), start, c_start)
    if k0 == 0 and w and t_us[0] == 0:  # only row 0 can have t = 0
        second = np.where(nxt[1:2] < w, nxt[1:2], PENDING)
        start = np.where(start == 0, second, start)
    k = np.arange(k0, k0 + w, dtype=np.int64).reshape((w,) + (1,) * len(shape))
    started = start <= k
    t_start = np.where(started, t_us[np.minimum(start, t_us.size - 1)], np.int64(-1))
    last_start = np.where(started[-1], start[-1], PENDING) if w else c_start
    return t_start, reset[-1] if w else c_reset, last_start


@dataclass
class CommanderCarry:
    """What the commander remembers from the rows before a window (one value per point)."""

    arm_start: IntArray  # last arming row (-1: never; see start() for an arming before row 0)
    last_takeoff: IntArray  # last takeoff row (-1: never)
    lf_landed: IntArray  # last row with landed False (-1: never)
    landed: BoolArray  # landed in the last row (True at boot)
    armed: BoolArray  # effective armed in the last row (False at boot)
    last_disarm: IntArray  # last auto-disarm row (-1: never)
    pre_arm_us: IntArray  # time of an arming before the first row (-1: none), see start()

    @classmethod
    def boot(cls, p: int) -> CommanderCarry:
        none = np.full(p, -1, np.int64)
        return cls(
            none,
            none.copy(),
            none.copy(),
            np.ones(p, np.bool_),
            np.zeros(p, np.bool_),
            none.copy(),
            none.copy(),
        )

    @classmethod
    def start(cls, p: int, start: McStart) -> CommanderCarry:
        """The commander before the first row as ``start`` describes it (see
        :class:`fwland.detector.mc_model.McStart`). An arming before the first row counts as an
        arming at row 0 at the time ``pre_arm_us`` (a takeoff from row 0 on is after it), or,
        with a takeoff since, as row -1 (``last_takeoff`` -1 >= ``arm_start`` -1)."""
        c = cls.boot(p)
        c.landed[:] = start.landed
        armed_us = start.armed_since_us
        if armed_us is not None:
            c.armed[:] = True
            c.pre_arm_us[:] = armed_us
            c.arm_start[:] = -1 if start.taken_off else 0
        return c

    def take(self, cols: IntArray) -> CommanderCarry:
        return CommanderCarry(*(getattr(self, f)[cols] for f in COMMANDER_FIELDS))


COMMANDER_FIELDS = (
    "arm_start",
    "last_takeoff",
    "lf_landed",
    "landed",
    "armed",
    "last_disarm",
    "pre_arm_us",
)


def auto_disarm(
    landed: BoolArray,
    armed: BoolArray,
    timing: Timing,
    land_us: IntArray,
    prflt_us: IntArray,
    k0: int = 0,
    carry: CommanderCarry | None = None,
) -> tuple[BoolArray, CommanderCarry]:
    """The commander's auto-disarm (:class:`fwland.detector.commander.AutoDisarm`) on ``(w, P)``
    landed and (effective) armed states of rows ``k0...``; delays ``(P,)`` in microseconds,
    -1 where the parameter disables the rule (<= 0).

    A takeoff is an armed landed True -> False (the detector boots landed). After a takeoff in
    the current armed period the hysteresis is fed ``landed`` (COM_DISARM_LAND): it fires once
    a landed run after the takeoff has lasted the delay. Before it, it is fed True
    (COM_DISARM_PRFLT): it fires the delay after the arming row. Returns ``disarm`` and the
    carry after the last row (``last_disarm`` included).
    """
    w, p = landed.shape
    t_us = timing.t_us
    c = carry if carry is not None else CommanderCarry.boot(p)
    prev_landed = np.concatenate((c.landed[None], landed[:-1]))
    prev_armed = np.concatenate((c.armed[None], armed[:-1]))
    takeoff = armed & prev_landed & ~landed
    edges = armed & ~prev_armed
    arm_start = (
        last_index(edges, k0, c.arm_start) if edges.any() else np.broadcast_to(c.arm_start, (w, p))
    )
    last_takeoff = (
        last_index(takeoff, k0, c.last_takeoff)
        if takeoff.any()
        else np.broadcast_to(c.last_takeoff, (w, p))
    )
    taken_off = last_takeoff >= arm_start
    lf = last_index(~landed, k0, c.lf_landed)
    tk = t_us[k0 : k0 + w, None]
    fire = np.zeros((w, p), dtype=np.bool_)
    land_groups = np.unique(land_us[land_us >= 0])
    for d in land_groups.tolist():
        e = timing.elapsed(d, d)[k0 : k0 + w, None]
        if land_groups.size == 1 and np.all(land_us == d):  # one delay: whole arrays
            fire |= taken_off & (lf < e)
            continue
        cols = np.flatnonzero(land_us == d)
        fire[:, cols] |= taken_off[:, cols] & (lf[:, cols] < e)
    pre = np.flatnonzero(prflt_us >= 0)
    if pre.size:
        whole = pre.size == p
        a = arm_start if whole else arm_start[:, pre]
        pre_arm = (c.pre_arm_us if whole else c.pre_arm_us[pre])[None, :]
        t_arm = np.where((a == 0) & (pre_arm >= 0), pre_arm, t_us[np.maximum(a, 0)])
        due = tk >= t_arm + (prflt_us if whole else prflt_us[pre])[None, :]
        hit = ~(taken_off if whole else taken_off[:, pre]) & (a >= 0) & due
        if whole:
            fire |= hit
        else:
            fire[:, pre] |= hit
    disarm = armed & fire
    last_disarm = (
        last_index(disarm, k0, c.last_disarm)
        if disarm.any()
        else np.broadcast_to(c.last_disarm, (w, p))
    )
    if w == 0:
        return disarm, c
    out = CommanderCarry(
        arm_start[-1].copy(),
        last_takeoff[-1].copy(),
        lf[-1],
        landed[-1],
        armed[-1],
        last_disarm[-1].copy(),
        c.pre_arm_us.copy(),
    )
    return disarm, out


def latch_disarm(
    armed_in: BoolArray, disarm: BoolArray, last_off: IntArray, k0: int, last_disarm: IntArray
) -> BoolArray:
    """The armed state the detector sees on rows ``k0...``: the input, False from the row after
    an auto-disarm until the input goes False (``AutoDisarm.effective_armed``). ``armed_in`` and
    ``last_off`` (the last row with the input False, global) ``(w,)``, ``disarm`` ``(w, P)``,
    ``last_disarm`` the last disarm row before ``k0``."""
    if not disarm.any():
        return np.asarray(armed_in[:, None] & ~(last_disarm[None, :] > last_off[:, None]))
    last_d = last_index(disarm, k0, last_disarm)
    before = np.concatenate((last_disarm[None], last_d[:-1]))
    return np.asarray(armed_in[:, None] & ~(before > last_off[:, None]))


def delays_us(values_s: Sequence[float]) -> IntArray:
    """Commander delay parameters in microseconds, -1 where disabled (<= 0)."""
    return np.array(
        [seconds_to_us(v) if np.float32(v) > 0 else -1 for v in values_s], dtype=np.int64
    )


# --- the comparisons, once per distinct threshold ----------------------------------------------


@dataclass(frozen=True)
class Column:
    """``(n, G)`` values for G distinct thresholds and the group of each point (``(P,)``)."""

    values: npt.NDArray[Any]
    idx: IntArray

    def of(self, cols: IntArray, k0: int = 0, k1: int | None = None) -> npt.NDArray[Any]:
        """The ``(k1 - k0, len(cols))`` values of the points ``cols`` on rows ``k0...k1``."""
        g = self.idx[cols]
        if np.all(g == g[0]):  # one group: a broadcast copy is cheaper than a gather
            return np.repeat(self.values[k0:k1, g[0] : g[0] + 1], g.size, axis=1)
        return np.asarray(self.values[k0:k1][:, g])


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


def features(
    prep: Prepared, points: Sequence[ParamSet]
) -> tuple[Features, list[McThresholds], Timing]:
    """The comparisons of every distinct threshold, each point's thresholds, and the timing."""
    pf = prep.profile
    timing = Timing(prep.t_us, prep.factor3)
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
            lambda t: rise(_pick(ff_cond, thr, t), timing, t.ffall_us, False)[0],
        )
    min8 = None
    if pf.min_thrust_8s_hysteresis:
        min8 = Column(_min8(prep, minimal.values, timing), minimal.idx)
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
    return feats, thr, timing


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
    """Free fall (never while a VTOL flies as a fixed wing)."""
    if prep.profile.freefall_params and not (F32(0.1) <= t.ffall_acc_m_s2 <= F32(10.0)):
        return np.zeros(prep.t_us.shape, np.bool_)
    return np.asarray((prep.acc < t.ffall_acc_m_s2) & prep.rotary)


def _min8(prep: Prepared, minimal: BoolArray, timing: Timing) -> BoolArray:
    """The v1.14+ 8 s minimal-thrust Hysteresis ``(n, G)``: updated only on the rows where the
    multicopter logic runs (not while a VTOL flies as a fixed wing, where it is not read)."""
    rows = np.flatnonzero(prep.rotary)
    out = np.zeros(minimal.shape, dtype=np.bool_)
    if rows.size == prep.t_us.size:
        return rise(minimal, timing, MIN_THRUST_HOLD_US, False)[0]
    if rows.size:
        sub = Timing(prep.t_us[rows], np.zeros(rows.size, np.bool_))
        out[rows] = rise(minimal[rows], sub, MIN_THRUST_HOLD_US, False)[0]
    return out


def min_thrust_held(t_start: IntArray, t_us: IntArray) -> BoolArray:
    """``_min_thrust_start > 0 && now - _min_thrust_start > 8 s`` (start times from
    :func:`run_start`, rows ``t_us``)."""
    return np.asarray((t_start > 0) & (t_us[:, None] - t_start > MIN_THRUST_HOLD_US))


def stage_delays(thr: Sequence[McThresholds]) -> tuple[IntArray, IntArray]:
    """(factor-1, factor-3) trigger times ``(P, 3)`` per point: ground contact, maybe landed,
    landed."""
    d1 = np.array([t.stage_us[1] for t in thr], dtype=np.int64).reshape(-1, 3)
    d3 = np.array([t.stage_us[3] for t in thr], dtype=np.int64).reshape(-1, 3)
    return d1, d3
