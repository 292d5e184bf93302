"""The multicopter detector's fast form: one trace, many parameter points (docs/multicopter.md).

:func:`run_mc_grid` evaluates every point of a grid on one trace, :func:`run_mc_fast` one point
with all its intermediate columns (``fwland detect --vehicle multicopter``); property tests prove
both equal to :func:`fwland.detector.mc_reference.run_mc_reference`. How it stays exact:

1. Every comparison that does not depend on the stages' own states is evaluated once per
   distinct threshold, for the whole trace (:func:`fwland.detector.mc_grid_parts.features`).
2. The stages feed back on themselves only through the previous cycle: the x2.5 widening (while
   landed / maybe landed, or the 2 s land phase), the descent gating of ground contact (open
   unless maybe landed or landed), the seed rules' reversed stage order, and auto-disarm (the
   detector sees disarmed after it fires). A *pass* takes an assumed history of the
   (ground contact, maybe landed, landed, armed) states of every point, evaluates all conditions
   and the three Hysteresis stages and the commander as whole-trace array operations, and yields
   the history they imply. A point whose implied history equals its assumed one is exact (by
   induction over the cycles: each cycle then sees the true previous states). Otherwise the
   implied history is the next assumption; it is right at least one cycle further than the
   last, and in practice a pass fixes every state change whose cause was assumed right, so a
   trace needs about one pass per state change that the feedback moves (measured: see
   ``scripts/bench_mc_detector.py`` and the property tests).
3. Only unsolved points take further passes; points unsolved after :data:`MAX_PASSES` run
   through the reference, counted in
   :attr:`~fwland.detector.mc_model.McGridOutput.reference_points` (the property tests assert
   none).

Arrays are ``(n, P)``: one row per cycle, processed in column chunks of at most
:data:`CHUNK_CELLS` cells.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.params import ParamSet
from fwland.core.profiles_mc import get_mc_profile
from fwland.detector.mc_grid_parts import (
    Features,
    Prepared,
    active_run_start,
    auto_disarm,
    delays_us,
    features,
    latch_disarm,
    min_thrust_timer,
    prepare,
    rise,
    stage_delays,
)
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import (
    LAND_PHASE_TIME_US,
    MC_FLAG_COLUMNS,
    MC_FLOAT_COLUMNS,
    McGridOutput,
    McOutput,
    McThresholds,
)
from fwland.detector.mc_reference import run_mc_reference

BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

#: Passes before a point falls back to the reference (each pass is right at least one cycle
#: further; measured on the property tests' traces and the benchmark: far fewer are needed).
MAX_PASSES = 64
#: Work on at most this many (cycle, point) cells at once.
CHUNK_CELLS = 4_000_000


@dataclass
class _History:
    """Assumed or implied per-point state histories ``(n, c)``."""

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
class _Pass:
    """One pass over a chunk of points: the implied history and what the outputs need."""

    history: _History
    freefall: BoolArray
    disarm: BoolArray
    flags: dict[str, npt.NDArray[Any]]


def _previous(x: BoolArray) -> BoolArray:
    """The state before each cycle (the stages boot True)."""
    return np.concatenate((np.ones((1, x.shape[1]), np.bool_), x[:-1]), axis=0)


def _solve_pass(
    prep: Prepared,
    feats: Features,
    thr: Sequence[McThresholds],
    cols: IntArray,
    assumed: _History,
    keep_flags: bool,
) -> _Pass:
    """Evaluate the points ``cols`` on the ``assumed`` history (see the module docstring)."""
    pf = prep.profile
    t = prep.t_us
    tk = t[:, None]
    armed = assumed.armed
    gc_prev, ml_prev, ld_prev = (_previous(x) for x in (assumed.gc, assumed.ml, assumed.ld))
    if pf.widening == "landed":
        widened = ld_prev
    elif pf.widening == "maybe_landed":
        widened = ml_prev
    elif pf.seed_rules:  # _landed_time set from last cycle's maybe landed, while armed
        lt = active_run_start(armed, ml_prev, t)
        widened = tk - np.maximum(lt, 0) < LAND_PHASE_TIME_US
    else:  # _landed_time set from this cycle's maybe landed, every cycle; read next cycle
        lt = active_run_start(np.ones_like(armed), assumed.ml, t)
        lt_prev = np.concatenate((np.zeros((1, lt.shape[1]), np.int64), lt[:-1]), axis=0)
        widened = tk - np.maximum(lt_prev, 0) < LAND_PHASE_TIME_US
    vert = np.where(widened, feats.vert_wide.of(cols), feats.vert_narrow.of(cols))
    rot = np.where(widened, feats.rot_wide.of(cols), feats.rot_narrow.of(cols))
    low, minimal = feats.low.of(cols), feats.minimal.of(cols)
    horiz, desc = feats.horiz.of(cols), feats.in_descend.of(cols)
    freefall = feats.freefall.of(cols)
    d1, d3 = stage_delays([thr[c] for c in cols.tolist()])
    f3 = prep.factor3 if prep.factor3.any() else None

    def stage(cond: BoolArray, i: int) -> BoolArray:
        return rise(cond, t, d1[:, i], True, d3[:, i], f3)

    if feats.min8 is not None:
        held_8s = feats.min8.of(cols)
    else:
        held_8s = min_thrust_timer(prep, minimal, armed)
    cs = prep.close_or_skip[:, None]
    if not pf.seed_rules:  # order: ground contact, maybe landed, landed
        gate_open = ~prep.climb[:, None] | ml_prev | ld_prev | desc
        gc_cond = ~armed | (cs & low & gate_open & ~horiz & ~vert)
        gc = stage(gc_cond, 0)
        vest = (prep.lpos & prep.v_z_valid)[:, None]
        ml_cond = ~armed | (minimal & ~freefall & ~rot & np.where(vest, gc, held_8s))
        ml = stage(ml_cond, 1)
        ld = stage(~armed | ml, 2)
    else:  # order: landed, maybe landed, ground contact (each sees the previous cycle)
        ld = stage(~armed | ml_prev, 2)
        lock = prep.lock[:, None]
        ml_cond = ~armed | np.where(~lock & ~rot, held_8s, gc_prev & minimal & ~rot)
        ml = stage(ml_cond, 1)
        hit_ground = desc & ~vert
        move_ok = (~horiz | ~prep.pos_lock[:, None]) & (~vert | ~lock)
        seen = prep.v_z_valid[:, None] & (low | hit_ground) & move_ok
        gc_cond = ~armed | prep.never[:, None] | seen
        gc = stage(gc_cond, 0)
    land = [delays_us(thr[c].disarm_land_s) for c in cols.tolist()]
    prflt = [delays_us(thr[c].disarm_prflt_s) for c in cols.tolist()]
    disarm = auto_disarm(ld, armed, t, land, prflt)
    implied = _History(gc, ml, ld, latch_disarm(prep.armed_in, disarm))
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
            "hover_thrust_norm": feats.hover.of(cols),
            "low_thrust_ceiling_norm": feats.low_ceiling.of(cols),
            "minimal_thrust_ceiling_norm": feats.min_ceiling.of(cols),
        }
    return _Pass(implied, freefall, disarm, flags)


def _initial(prep: Prepared, p: int) -> _History:
    """The first assumption: the boot state (all stages True) and the armed input."""
    n = prep.t_us.shape[0]
    ones = np.ones((n, p), dtype=np.bool_)
    armed = np.repeat(prep.armed_in[:, None], p, axis=1)
    return _History(ones, ones.copy(), ones.copy(), armed)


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


def _solve(inputs: MulticopterInputs, pts: tuple[ParamSet, ...], keep_flags: bool) -> _Solution:
    """Every point's stages ``(n, P)`` by fixed-point passes (module docstring)."""
    profile = get_mc_profile(pts[0].profile)
    prep = prepare(inputs, profile)
    feats, thr = features(prep, pts)
    n, p = inputs.n, len(pts)
    out = {k: np.zeros((n, p), dtype=np.bool_) for k in ("gc", "ml", "ld", "ff", "armed", "disarm")}
    flags: dict[str, npt.NDArray[Any]] = {}
    step = max(1, CHUNK_CELLS // max(n, 1))
    passes_max = 0
    unsolved: list[int] = []
    for c0 in range(0, p, step):
        cols = np.arange(c0, min(p, c0 + step), dtype=np.int64)
        assumed = _initial(prep, cols.size)
        todo = np.arange(cols.size, dtype=np.int64)
        for k_pass in range(1, MAX_PASSES + 1):
            res = _solve_pass(prep, feats, thr, cols[todo], assumed, keep_flags)
            done = res.history.equal_columns(assumed)
            for name, arr in (
                ("gc", res.history.gc),
                ("ml", res.history.ml),
                ("ld", res.history.ld),
                ("armed", res.history.armed),
                ("ff", res.freefall),
                ("disarm", res.disarm),
            ):
                out[name][:, cols[todo[done]]] = arr[:, done]
            if keep_flags and done.any():
                for name, arr in res.flags.items():
                    if name not in flags:
                        flags[name] = np.zeros((n, p), dtype=arr.dtype)
                    flags[name][:, cols[todo[done]]] = arr[:, done]
            passes_max = max(passes_max, k_pass)
            if done.all():
                todo = todo[:0]
                break
            keep = np.flatnonzero(~done)
            assumed = res.history.take(keep)
            todo = todo[keep]
        unsolved.extend(cols[todo].tolist())
    for j in unsolved:
        ref = run_mc_reference(inputs, pts[j])
        for name, field in (
            ("gc", "ground_contact"),
            ("ml", "maybe_landed"),
            ("ld", "landed"),
            ("ff", "freefall"),
            ("armed", "armed"),
            ("disarm", "disarm"),
        ):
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


def run_mc_grid(inputs: MulticopterInputs, points: Sequence[ParamSet]) -> McGridOutput:
    """Evaluate every parameter point on one trace; equal, exactly, to
    :func:`~fwland.detector.mc_reference.run_mc_reference` point by point.

    ``points`` must share one multicopter profile. Returns
    :class:`~fwland.detector.mc_model.McGridOutput` with ``(n, P)`` bool arrays.
    """
    pts = _check_points(points)
    sol = _solve(inputs, pts, keep_flags=False)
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


def run_mc_fast(inputs: MulticopterInputs, params: ParamSet) -> McOutput:
    """One point through the fast form, with every output column (``fwland detect``)."""
    sol = _solve(inputs, _check_points([params]), keep_flags=True)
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
