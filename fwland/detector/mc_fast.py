"""The multicopter detector's fast form: one trace, many parameter points (docs/multicopter.md).

:func:`run_mc_grid` evaluates every point of a grid on one trace, :func:`run_mc_fast` one point
with all its intermediate columns (``fwland detect --vehicle multicopter``); property tests prove
both equal to :func:`fwland.detector.mc_reference.run_mc_reference`. How it stays exact:

1. Every comparison that does not depend on the stages' own states is evaluated once per
   distinct threshold, for the whole trace (:func:`fwland.detector.mc_fast_parts.features`).
2. The stages feed back on themselves only through the previous cycle: the x2.5 widening (while
   landed / maybe landed, or the 2 s land phase), the descent gating of ground contact (open
   unless maybe landed or landed), the seed rules' reversed stage order, and auto-disarm (the
   detector sees disarmed after it fires). The trace is solved window by window
   (:data:`WINDOW_ROWS` rows), each window from the exact *carry* of the rows before it (stage
   states, the last-False rows of their conditions, the timers, the commander). A *pass* takes
   an assumed history of the (ground contact, maybe landed, landed, armed) states of every point
   in the window, evaluates all conditions, the three Hysteresis stages and the commander as
   array operations, and yields the history they imply. A point whose implied history equals
   its assumed one is exact (by induction over the cycles: each cycle then sees the true
   previous states). Otherwise the implied history is the next assumption; it is right at least
   one cycle further than the last, so a window converges in at most ``WINDOW_ROWS + 1`` passes
   and in practice in one to three (the first guess holds the carried states).
3. Two kinds of window need no check: a *quiet* stretch (armed, and for every threshold no
   ground contact and no maybe landed possible, e.g. in flight: everything False, taken as one
   window however long) and a disarmed window (every condition True whatever the feedback).
4. Only unsolved points take further passes; points unsolved after :data:`MAX_PASSES` passes in
   a window run through the reference, counted in
   :attr:`~fwland.detector.mc_model.McGridOutput.reference_points` (the property tests assert
   none).

Arrays are ``(w, P)``: one row per cycle of the window, one column per point (at most
:data:`CHUNK_POINTS` at once). ``scripts/bench_mc_detector.py`` measures the speed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.params import ParamSet
from fwland.core.profiles_mc import get_mc_profile
from fwland.detector.mc_fast_parts import (
    COMMANDER_FIELDS,
    PENDING,
    CommanderCarry,
    Features,
    Prepared,
    Timing,
    auto_disarm,
    delays_us,
    features,
    last_index,
    latch_disarm,
    min_thrust_held,
    next_index,
    prepare,
    rise,
    run_start,
    stage_delays,
)
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import (
    BOOT,
    LAND_PHASE_TIME_US,
    MC_FLAG_COLUMNS,
    MC_FLOAT_COLUMNS,
    McGridOutput,
    McOutput,
    McStart,
    McThresholds,
)
from fwland.detector.mc_reference import run_mc_reference

BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

#: Passes per window before a point falls back to the reference (each pass is right at least
#: one cycle further; measured on the property tests' traces and the benchmark: far fewer).
MAX_PASSES = 64
#: Rows per window: the solver converges window by window.
WINDOW_ROWS = 256
#: Work on at most this many points at once.
CHUNK_POINTS = 1024


@dataclass
class _History:
    """Assumed or implied per-point state histories ``(w, c)`` of one window."""

    gc: BoolArray
    ml: BoolArray
    ld: BoolArray
    armed: BoolArray

    def equal_columns(self, other: _History) -> BoolArray:
        """Columns where every history agrees."""
        same = (self.gc == other.gc) & (self.ml == other.ml) & (self.ld == other.ld)
        same &= self.armed == other.armed
        return np.asarray(same.all(axis=0))

    def take(self, cols: IntArray) -> _History:
        return _History(self.gc[:, cols], self.ml[:, cols], self.ld[:, cols], self.armed[:, cols])


@dataclass
class _Carry:
    """Everything a window needs from the rows before it, one value per point."""

    gc: BoolArray  # stage states in the last row (True at boot)
    ml: BoolArray
    ld: BoolArray
    lf: list[IntArray]  # last-False rows of the three stage conditions
    lt: tuple[IntArray, IntArray]  # _landed_time run_start carry
    timer: tuple[IntArray, IntArray]  # _min_thrust_start run_start carry
    commander: CommanderCarry

    @classmethod
    def start(cls, p: int, start: McStart) -> _Carry:
        """The carry before the first row: PX4's boot, or the state ``start`` describes (the
        stages' last-False rows stay -1: :func:`rise` starts them from ``start``'s states)."""

        def none() -> IntArray:
            return np.full(p, -1, np.int64)

        def timer() -> tuple[IntArray, IntArray]:
            return (none(), np.full(p, PENDING, np.int64))

        return cls(
            np.full(p, start.ground_contact, np.bool_),
            np.full(p, start.maybe_landed, np.bool_),
            np.full(p, start.landed, np.bool_),
            [none(), none(), none()],
            timer(),
            timer(),
            CommanderCarry.start(p, start),
        )

    def take(self, cols: IntArray) -> _Carry:
        return _Carry(
            self.gc[cols],
            self.ml[cols],
            self.ld[cols],
            [x[cols] for x in self.lf],
            (self.lt[0][cols], self.lt[1][cols]),
            (self.timer[0][cols], self.timer[1][cols]),
            self.commander.take(cols),
        )

    def put(self, cols: IntArray, other: _Carry) -> None:
        """Store ``other`` (carries of the points ``cols``) into this carry."""
        self.gc[cols], self.ml[cols], self.ld[cols] = other.gc, other.ml, other.ld
        for mine, theirs in zip(self.lf, other.lf, strict=True):
            mine[cols] = theirs
        for mine2, theirs2 in ((self.lt, other.lt), (self.timer, other.timer)):
            mine2[0][cols], mine2[1][cols] = theirs2
        for name in COMMANDER_FIELDS:
            getattr(self.commander, name)[cols] = getattr(other.commander, name)


@dataclass
class _Pass:
    """One pass over a window: the implied history, the outputs and the carry after it."""

    history: _History
    freefall: BoolArray
    disarm: BoolArray
    carry: _Carry
    flags: dict[str, npt.NDArray[Any]]


def _previous(x: BoolArray, carry: BoolArray) -> BoolArray:
    """The state before each row of the window."""
    return np.concatenate((carry[None], x[:-1]), axis=0)


@dataclass(frozen=True)
class _Context:
    """What every pass over a chunk of points shares."""

    prep: Prepared
    feats: Features
    timing: Timing
    thr: tuple[McThresholds, ...]
    last_off: IntArray  # last row with the armed input False (global, -1: none)
    land_us: IntArray  # COM_DISARM_LAND per point (-1: off)
    prflt_us: IntArray  # COM_DISARM_PRFLT per point (-1: off)
    stage_1: IntArray  # (P, 3) stage trigger times, range factor 1
    stage_3: IntArray  # ... factor 3
    quiet: BoolArray  # rows where every stage condition is False for every point (if armed)
    next_loud: IntArray  # first row >= k that is not quiet (n: none)
    init: tuple[bool, bool, bool]  # stage states before the first row (McStart)


def _solve_pass(
    ctx: _Context,
    cols: IntArray,
    k0: int,
    k1: int,
    assumed: _History,
    carry: _Carry,
    keep_flags: bool,
) -> _Pass:
    """Evaluate the points ``cols`` on rows ``k0...k1`` given the ``assumed`` history there and
    the exact ``carry`` from the rows before (see the module docstring)."""
    prep, feats, timing = ctx.prep, ctx.feats, ctx.timing
    pf = prep.profile
    t = prep.t_us
    tk = t[k0:k1, None]
    armed = assumed.armed
    rotary = prep.rotary[k0:k1, None]  # the MC logic runs (else a VTOL flying as a fixed wing)
    gc_prev = _previous(assumed.gc, carry.gc)
    ml_prev = _previous(assumed.ml, carry.ml)
    ld_prev = _previous(assumed.ld, carry.ld)
    lt_carry = carry.lt
    if pf.widening == "landed":
        widened = ld_prev
    elif pf.widening == "maybe_landed":
        widened = ml_prev
    elif pf.seed_rules:  # _landed_time set from last row's maybe landed, while armed
        lt, *lt_next = run_start(armed & rotary, ml_prev, t, k0, carry.lt)
        lt_carry = (lt_next[0], lt_next[1])
        widened = tk - np.maximum(lt, 0) < LAND_PHASE_TIME_US
    else:  # _landed_time set from this row's maybe landed, every row; read in the next row
        lt, *lt_next = run_start(np.broadcast_to(rotary, armed.shape), assumed.ml, t, k0, carry.lt)
        lt_carry = (lt_next[0], lt_next[1])
        before = np.where(carry.lt[1] <= k0 - 1, t[np.minimum(carry.lt[1], t.size - 1)], 0)
        lt_prev = np.concatenate((before[None], lt[:-1]), axis=0)
        widened = tk - np.maximum(lt_prev, 0) < LAND_PHASE_TIME_US

    def of(column: object) -> npt.NDArray[Any]:
        return column.of(cols, k0, k1)  # type: ignore[attr-defined]

    vert = np.where(widened, of(feats.vert_wide), of(feats.vert_narrow))
    rot = np.where(widened, of(feats.rot_wide), of(feats.rot_narrow))
    low, minimal = of(feats.low), of(feats.minimal)
    horiz, desc = of(feats.horiz), of(feats.in_descend)
    freefall = of(feats.freefall)
    d1, d3 = ctx.stage_1[cols], ctx.stage_3[cols]
    lf_out: list[IntArray] = [carry.lf[0], carry.lf[1], carry.lf[2]]

    def stage(cond: BoolArray, i: int) -> BoolArray:
        state, lf = rise(cond, timing, d1[:, i], ctx.init[i], d3[:, i], k0, carry.lf[i])
        lf_out[i] = lf[-1]
        return state

    timer_carry = carry.timer
    if feats.min8 is not None:
        held_8s = of(feats.min8)
    else:
        start, *timer_next = run_start(armed & rotary, minimal, t, k0, carry.timer)
        timer_carry = (timer_next[0], timer_next[1])
        held_8s = min_thrust_held(start, t[k0:k1])
    cs = prep.close_or_skip[k0:k1, None]
    if not pf.seed_rules:  # order: ground contact, maybe landed, landed
        gate_open = ~prep.climb[k0:k1, None] | ml_prev | ld_prev | desc
        gc_cond = ~armed | (cs & low & gate_open & ~horiz & ~vert)
        gc = stage(gc_cond, 0)
        vest = (prep.lpos & prep.v_z_valid)[k0:k1, None]
        ml_cond = ~armed | (rotary & minimal & ~freefall & ~rot & np.where(vest, gc, held_8s))
        ml = stage(ml_cond, 1)
        ld = stage(~armed | (rotary & ml), 2)
    else:  # order: landed, maybe landed, ground contact (each sees the previous row)
        ld = stage(~armed | (rotary & ml_prev), 2)
        lock = prep.lock[k0:k1, None]
        ml_cond = ~armed | (rotary & np.where(~lock & ~rot, held_8s, gc_prev & minimal & ~rot))
        ml = stage(ml_cond, 1)
        hit_ground = desc & ~vert
        move_ok = (~horiz | ~prep.pos_lock[k0:k1, None]) & (~vert | ~lock)
        seen = prep.v_z_valid[k0:k1, None] & (low | hit_ground) & move_ok
        gc_cond = ~armed | prep.never[k0:k1, None] | seen
        gc = stage(gc_cond, 0)
    disarm, commander = auto_disarm(
        ld, armed, timing, ctx.land_us[cols], ctx.prflt_us[cols], k0, carry.commander
    )
    armed_next = latch_disarm(
        prep.armed_in[k0:k1], disarm, ctx.last_off[k0:k1], k0, carry.commander.last_disarm
    )
    implied = _History(gc, ml, ld, armed_next)
    new_carry = _Carry(gc[-1], ml[-1], ld[-1], lf_out, lt_carry, timer_carry, commander)
    flags: dict[str, npt.NDArray[Any]] = {}
    if keep_flags:
        flags = {
            "ground_contact_raw": gc_cond,
            "maybe_landed_raw": ml_cond,
            "low_thrust": low,
            "minimal_thrust": minimal,
            "vertical_movement": vert,
            "horizontal_movement": horiz,
            "rotational_movement": rot,
            "in_descend": desc,
            "close_to_ground_or_skipped": np.broadcast_to(cs, gc.shape),
            "hover_thrust_norm": of(feats.hover),
            "low_thrust_ceiling_norm": of(feats.low_ceiling),
            "minimal_thrust_ceiling_norm": of(feats.min_ceiling),
        }
    return _Pass(implied, freefall, disarm, new_carry, flags)


def _quiet_rows(prep: Prepared, feats: Features) -> BoolArray:
    """Rows where, armed, no point can be in any stage whatever the feedback (flight): ground
    contact impossible for every threshold, maybe landed too (so landed as well). Only for the
    v1.11+ order; ``False`` everywhere for the seed rules."""
    n = prep.t_us.shape[0]
    if prep.profile.seed_rules:
        return np.zeros(n, np.bool_)
    vert = feats.vert_narrow.values.all(axis=1) & feats.vert_wide.values.all(axis=1)
    gc_false = ~prep.close_or_skip | ~feats.low.values.any(axis=1)
    gc_false |= feats.horiz.values.all(axis=1) | vert
    rot = feats.rot_narrow.values.all(axis=1) & feats.rot_wide.values.all(axis=1)
    ml_false = ~feats.minimal.values.any(axis=1) | feats.freefall.values.all(axis=1) | rot
    ml_false |= ~prep.rotary  # a VTOL flying as a fixed wing: maybe landed = not armed
    ml_false |= prep.lpos & prep.v_z_valid & gc_false
    return np.asarray(prep.armed_in & gc_false & ml_false)


def _quiet_pass(ctx: _Context, cols: IntArray, k0: int, k1: int, carry: _Carry) -> _Pass | None:
    """The window's result without a pass when it is quiet for every point (all rows in
    :attr:`_Context.quiet`, armed throughout, no auto-disarm possible), else None."""
    if not ctx.quiet[k0:k1].all():
        return None
    cc = carry.commander
    armed_before = cc.armed & ~(cc.last_disarm > ctx.last_off[k0])
    no_prflt = (cc.last_takeoff >= cc.arm_start) | cc.landed | (ctx.prflt_us[cols] < 0)
    if not (armed_before.all() and no_prflt.all()):
        return None
    w, c = k1 - k0, cols.size
    false = np.zeros((w, c), dtype=np.bool_)
    last = np.full(c, k1 - 1, dtype=np.int64)
    lt, timer = carry.lt, carry.timer
    if ctx.prep.profile.widening == "land_phase":
        lt = (last.copy(), np.full(c, np.iinfo(np.int64).max, np.int64))  # maybe landed False
    if ctx.feats.min8 is None:
        active = np.broadcast_to(ctx.prep.rotary[k0:k1, None], false.shape)
        _, *timer_next = run_start(
            active, ctx.feats.minimal.of(cols, k0, k1), ctx.prep.t_us, k0, carry.timer
        )
        timer = (timer_next[0], timer_next[1])
    commander = CommanderCarry(
        cc.arm_start.copy(),
        np.where(cc.landed, k0, cc.last_takeoff),
        last.copy(),
        np.zeros(c, np.bool_),
        np.ones(c, np.bool_),
        cc.last_disarm.copy(),
        cc.pre_arm_us.copy(),
    )
    new_carry = _Carry(
        false[0],
        false[0].copy(),
        false[0].copy(),
        [last, last.copy(), last.copy()],
        lt,
        timer,
        commander,
    )
    history = _History(false, false, false, ~false)
    return _Pass(history, ctx.feats.freefall.of(cols, k0, k1), false, new_carry, {})


def _first_guess(ctx: _Context, k0: int, k1: int, carry: _Carry) -> _History:
    """The states of the last row held, and the armed input with the carried disarm latch."""
    w, p = k1 - k0, carry.gc.size
    armed = ctx.prep.armed_in[k0:k1, None] & ~(
        carry.commander.last_disarm[None, :] > ctx.last_off[k0:k1, None]
    )
    return _History(
        np.repeat(carry.gc[None], w, axis=0),
        np.repeat(carry.ml[None], w, axis=0),
        np.repeat(carry.ld[None], w, axis=0),
        np.asarray(armed.reshape(w, p)),
    )


def _next_guess(assumed: _History, implied: _History) -> _History:
    """The next assumption: the implied history up to its first row that differs from the
    assumption (exact up to there), then the stage states of that row held.

    Rows after the first difference were computed from a wrong assumption, and a wrong stage
    state can sustain itself (maybe landed assumed False opens the descent gate, ground contact
    fails, maybe landed stays False): taking them over would move the exact prefix one row per
    pass. Holding the exact state instead costs one pass per real state change.
    """
    differs = (assumed.gc != implied.gc) | (assumed.ml != implied.ml) | (assumed.ld != implied.ld)
    differs |= assumed.armed != implied.armed
    first = np.argmax(differs, axis=0)  # every column differs somewhere
    rows = np.arange(differs.shape[0])[:, None]
    take = np.minimum(rows, first[None, :])

    def hold(x: BoolArray) -> BoolArray:
        return np.take_along_axis(x, take, axis=0)

    return _History(hold(implied.gc), hold(implied.ml), hold(implied.ld), implied.armed)


@dataclass
class _Solution:
    gc: BoolArray
    ml: BoolArray
    ld: BoolArray
    ff: BoolArray
    armed: BoolArray
    disarm: BoolArray
    flags: dict[str, npt.NDArray[Any]]
    passes: int
    reference_points: int


_OUT = ("gc", "ml", "ld", "ff", "armed", "disarm")


def _columns(idx: IntArray) -> slice | IntArray:
    """``idx`` as a slice when it is a contiguous range (a block write instead of a scatter)."""
    if idx.size and idx[-1] - idx[0] + 1 == idx.size:
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


def _solve(
    inputs: MulticopterInputs, pts: tuple[ParamSet, ...], keep_flags: bool, start: McStart
) -> _Solution:
    """Every point's stages ``(n, P)``, window by window, by fixed-point passes."""
    profile = get_mc_profile(pts[0].profile)
    prep = prepare(inputs, profile)
    feats, thr, timing = features(prep, pts)
    d1, d3 = stage_delays(thr)
    quiet_rows = _quiet_rows(prep, feats)
    ctx = _Context(
        prep,
        feats,
        timing,
        tuple(thr),
        last_index(~prep.armed_in),
        delays_us([q.disarm_land_s for q in thr]),
        delays_us([q.disarm_prflt_s for q in thr]),
        d1,
        d3,
        quiet_rows,
        next_index(~quiet_rows)[:-1],
        (start.ground_contact, start.maybe_landed, start.landed),
    )
    n, p = inputs.n, len(pts)
    out = {k: np.zeros((n, p), dtype=np.bool_) for k in _OUT}
    flags: dict[str, npt.NDArray[Any]] = {}
    passes_max = 0
    failed = np.zeros(p, dtype=np.bool_)
    for c0 in range(0, p, CHUNK_POINTS):
        cols = np.arange(c0, min(p, c0 + CHUNK_POINTS), dtype=np.int64)
        carry = _Carry.start(cols.size, start)
        k1 = 0
        while k1 < n:
            k0 = k1
            # a quiet stretch is one window however long; other windows have WINDOW_ROWS rows
            k1 = int(ctx.next_loud[k0]) if ctx.quiet[k0] else min(n, k0 + WINDOW_ROWS)
            live = np.flatnonzero(~failed[cols])
            if live.size == 0:  # every point of the chunk goes to the reference
                break
            quiet = None if keep_flags else _quiet_pass(ctx, cols[live], k0, k1, carry.take(live))
            if quiet is None and k1 - k0 > WINDOW_ROWS:  # quiet rows, but a point is not
                k1 = k0 + WINDOW_ROWS
            if quiet is not None:  # stages and disarm stay False (as initialised)
                where = _columns(cols[live])
                out["armed"][k0:k1, where] = True
                out["ff"][k0:k1, where] = quiet.freefall
                carry.put(live, quiet.carry)
                continue
            assumed = _first_guess(ctx, k0, k1, carry.take(live))
            todo = live
            for k_pass in range(1, MAX_PASSES + 1):
                sub = carry.take(todo)
                res = _solve_pass(ctx, cols[todo], k0, k1, assumed, sub, keep_flags)
                # disarmed throughout: every condition is True whatever the feedback (the
                # flags are not: the widening still follows the assumed states)
                disarmed = not keep_flags and not ctx.prep.armed_in[k0:k1].any()
                done = (
                    np.ones(todo.size, np.bool_) if disarmed else res.history.equal_columns(assumed)
                )
                idx = cols[todo[done]]
                whole = bool(done.all())
                where = _columns(idx)
                arrays = (res.history.gc, res.history.ml, res.history.ld, res.freefall)
                for name, arr in zip(_OUT, (*arrays, res.history.armed, res.disarm), strict=True):
                    out[name][k0:k1, where] = arr if whole else arr[:, done]
                for name, arr in res.flags.items():
                    if name not in flags:
                        flags[name] = np.zeros((n, p), dtype=arr.dtype)
                    flags[name][k0:k1, where] = arr if whole else arr[:, done]
                carry.put(todo[done], res.carry.take(np.flatnonzero(done)))
                passes_max = max(passes_max, k_pass)
                if done.all():
                    break
                keep = np.flatnonzero(~done)
                assumed = _next_guess(assumed.take(keep), res.history.take(keep))
                todo = todo[keep]
            else:
                failed[cols[todo]] = True
    unsolved = np.flatnonzero(failed).tolist()
    for j in unsolved:
        ref = run_mc_reference(inputs, pts[j], start)
        fields = ("ground_contact", "maybe_landed", "landed", "freefall", "armed", "disarm")
        for name, field in zip(_OUT, fields, strict=True):
            out[name][:, j] = getattr(ref, field)
        if keep_flags:
            for name in (*MC_FLAG_COLUMNS, *MC_FLOAT_COLUMNS):
                arr = getattr(ref, name)
                if name not in flags:
                    flags[name] = np.zeros((n, p), dtype=arr.dtype)
                flags[name][:, j] = arr
    return _Solution(
        out["gc"],
        out["ml"],
        out["ld"],
        out["ff"],
        out["armed"],
        out["disarm"],
        flags,
        passes_max,
        len(unsolved),
    )


def _check_points(points: Sequence[ParamSet]) -> tuple[ParamSet, ...]:
    pts = tuple(points)
    if not pts:
        raise ValueError("run_mc_grid needs at least one parameter point")
    profiles = sorted({q.profile for q in pts})
    if len(profiles) != 1:
        raise ValueError(f"run_mc_grid points must share one profile, got {profiles}")
    get_mc_profile(profiles[0])
    return pts


def run_mc_grid(
    inputs: MulticopterInputs, points: Sequence[ParamSet], start: McStart = BOOT
) -> McGridOutput:
    """Evaluate every parameter point on one trace; equal, exactly, to
    :func:`~fwland.detector.mc_reference.run_mc_reference` point by point (from the same
    ``start``: PX4's boot unless given).

    ``points`` must share one multicopter profile. Returns
    :class:`~fwland.detector.mc_model.McGridOutput` with ``(n, P)`` bool arrays.
    """
    pts = _check_points(points)
    if inputs.n:
        start.check(float(inputs.t_s[0]))
    sol = _solve(inputs, pts, keep_flags=False, start=start)
    return McGridOutput(
        points=pts,
        t_s=inputs.t_s,
        ground_contact=sol.gc,
        maybe_landed=sol.ml,
        landed=sol.ld,
        freefall=sol.ff,
        armed=sol.armed,
        disarm=sol.disarm,
        passes=sol.passes,
        reference_points=sol.reference_points,
    )


def run_mc_fast(inputs: MulticopterInputs, params: ParamSet, start: McStart = BOOT) -> McOutput:
    """One point through the fast form, with every output column (``fwland detect``)."""
    if inputs.n:
        start.check(float(inputs.t_s[0]))
    sol = _solve(inputs, _check_points([params]), keep_flags=True, start=start)
    flags: dict[str, Any] = {k: sol.flags[k][:, 0].astype(np.bool_) for k in MC_FLAG_COLUMNS}
    flags |= {k: sol.flags[k][:, 0].astype(np.float64) for k in MC_FLOAT_COLUMNS}
    return McOutput(
        t_s=inputs.t_s,
        ground_contact=sol.gc[:, 0],
        maybe_landed=sol.ml[:, 0],
        landed=sol.ld[:, 0],
        freefall=sol.ff[:, 0],
        armed=sol.armed[:, 0],
        disarm=sol.disarm[:, 0],
        params=params,
        **flags,
    )
