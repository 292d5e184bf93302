"""The fast form of the fixed-wing detector: one trace, many parameter points (docs/profiles.md).

:func:`run_grid` evaluates every point of a grid on one trace, :func:`run_fast` one point with
its filter states (``fwland detect``); property tests prove both equal to
:func:`fwland.detector.reference.run_reference`. How it stays exact and cheap:

1.-3. The parameter-free filters run once per trace; raw landed and the landed hysteresis are
   evaluated for the whole grid at once (:mod:`fwland.detector.fast_landed`).
4. Auto-disarm is computed from each point's landed runs (:mod:`fwland.detector.fast_disarm`).
5. Feedback: an auto-disarm freezes the filters until re-arm, and the clamp only holds while
   landed. A disarm with no later re-arm is patched exactly (from the next cycle the
   detector is disarmed: raw True, filters frozen). Points whose own outputs contradict the
   assumed armed state or clamp rows (re-arm after a disarm, clamp meeting landed False) get
   another pass with the assumption derived from their outputs (:func:`_solve`); each pass
   is right further into the trace, and the reference is the last resort: points still unsolved
   after :data:`MAX_PASSES` passes run through :func:`~fwland.detector.reference.run_reference`,
   counted in :attr:`~fwland.detector.model.GridOutput.reference_points` (the property tests
   assert none on generated traces).

Arrays are ``(n, P)``, C order: one row per cycle, so the common row operations (broadcast
fills, row gathers, the landed-run diff) are contiguous.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from fwland.core.arrays import BoolArray, IntArray
from fwland.core.params import ParamSet
from fwland.detector.fast_disarm import (
    GridChunk,
    disarm_sequence,
    latch,
    patch_after_disarm,
    rearm_follows,
)
from fwland.detector.fast_landed import Filters, Prepared, filter_pass, prepare, raw_and_landed
from fwland.detector.hysteresis import seconds_to_us_array
from fwland.detector.inputs import DetectorInputs
from fwland.detector.model import (
    FILTER_COLUMNS,
    TRIGGER_TIME,
    DetectorOutput,
    GridOutput,
    point_column,
)
from fwland.detector.reference import run_reference


def evaluate(prep: Prepared, filt: Filters, gate: BoolArray, pts: Sequence[ParamSet]) -> GridChunk:
    """Thresholds, hysteresis and auto-disarm for ``pts`` on filters computed with ``gate``.

    ``prep.armed_in`` and ``prep.clamp`` are the assumption of this pass (see :func:`_solve`).
    A point is exact when the armed state and clamp rows its own outputs imply agree with the
    assumption; otherwise ``next_armed`` / ``clamp_bad`` tell the next pass what to assume.
    """
    n, p = gate.shape[0], len(pts)
    raw, landed = raw_and_landed(prep, filt, gate, pts)
    disarm, kd, n_encoded = disarm_sequence(prep, landed, pts)
    exact = np.ones(p, dtype=np.bool_)
    next_armed: dict[int, BoolArray] = {}
    first_pass = prep.armed_in is prep.armed_raw
    if first_pass:  # only a final disarm, no re-arm after it: nothing to check
        simple = (kd >= 0) & (n_encoded == 0) & ~rearm_follows(prep.armed_raw, kd)
        todo = np.flatnonzero(((kd >= 0) | (n_encoded > 0)) & ~simple)
    else:
        todo = np.arange(p)
    for j in todo.tolist():
        if first_pass and n_encoded[j] == 0:
            derived = latch(prep.armed_raw, np.array([kd[j]]))
        else:
            derived = latch(prep.armed_raw, np.flatnonzero(disarm[:, j]))
            stop = int(kd[j]) + 1 if kd[j] >= 0 else n
            if np.array_equal(derived[:stop], prep.armed_in[:stop]) and not derived[stop:].any():
                continue
        exact[j] = False
        next_armed[j] = derived
    kd = np.where(exact, kd, -1)
    armed = np.ones((n, p), dtype=np.bool_)  # whole-row writes: much faster than broadcasting
    armed[np.flatnonzero(~prep.armed_in)] = False
    chunk = GridChunk(landed, raw, disarm, armed, exact, next_armed, np.zeros(p, dtype=np.bool_))
    trig_us = seconds_to_us_array(point_column(pts, TRIGGER_TIME))
    patch_after_disarm(chunk, kd, prep.t_us, trig_us)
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


#: Passes with re-encoded armed states / clamp rows before a point falls back to the reference
#: (each costs one filter pass over the trace, about a tenth of a reference run). Measured on 400
#: generated traces of tests/property: none needed more than 3.
MAX_PASSES = 6


OUTPUTS = ("landed", "raw", "disarm", "armed")


def _solve(
    inputs: DetectorInputs, pts: tuple[ParamSet, ...], keep_filters: bool = False
) -> tuple[dict[str, BoolArray], list[Filters | None], int]:
    """Every point's outputs as ``(n, P)`` arrays (and, if asked, its filter states), and the
    number of points solved by the reference.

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
    return out, filters, int(np.count_nonzero(~done))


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
        new_clamp = derived_clamp(base.clamp_in, clamp, chunk.landed[:, c])
    return new_armed, new_clamp


def derived_clamp(clamp_in: BoolArray, assumed: BoolArray, landed: BoolArray) -> BoolArray:
    """The clamp rows a pass's ``landed`` implies, for the next pass to assume.

    The clamp holds at row k when it is requested and landed was True at k - 1; while it holds,
    raw landed is True, so landed stays True and the clamp holds to the end of the requested
    run ("sticky"). A hold therefore starts at a requested row whose previous row was landed
    and was not itself a row this pass assumed clamped (there, landed may be an artefact of the
    assumption), and lasts to the end of its run. Rows up to the pass's first wrong clamp row
    come out right (so each pass is right further into the trace), and a clamp requested while
    flying is not re-assumed row by row (measured: 3 of 400 generated traces took 7-17 passes
    with the plain "requested and landed before" rule and fell back to the reference; none needed
    more than 3 with this one).
    """
    n = clamp_in.shape[0]
    idx = np.arange(n, dtype=np.int64)
    prev_landed = np.concatenate(([True], landed[:-1]))  # the detector boots landed
    prev_assumed = np.concatenate(([False], assumed[:-1]))
    run_start = clamp_in & ~np.concatenate(([False], clamp_in[:-1]))
    start_of_run = np.maximum.accumulate(np.where(run_start, idx, -1))
    begins = clamp_in & prev_landed & ~prev_assumed
    last_begin = np.maximum.accumulate(np.where(begins, idx, -1))
    return np.asarray(clamp_in & (last_begin >= start_of_run))


def _frozen(filt: Filters, armed_pass: BoolArray, armed_out: BoolArray) -> Filters:
    """Filters held from a patched final disarm on (the pass assumed armed, the point is not)."""
    lost = np.flatnonzero(armed_pass & ~armed_out)
    if lost.size == 0:
        return filt
    k = int(lost[0])  # first disarmed cycle; the disarm fired at k - 1
    return tuple(np.concatenate((f[:k], np.repeat(f[k - 1], f.size - k))) for f in filt)


def run_grid(inputs: DetectorInputs, points: Sequence[ParamSet]) -> GridOutput:
    """Evaluate every parameter point on one trace; equal, exactly, to
    :func:`~fwland.detector.reference.run_reference` point by point.

    ``points`` must share one profile. Returns :class:`~fwland.detector.model.GridOutput` with
    ``(n, P)`` bool arrays (C order). The filters run once for the trace; thresholds,
    hysteresis and auto-disarm are vectorised over the grid, touching each (cycle, point) cell
    only a few times. Points whose auto-disarm is followed by a re-arm, or whose clamp meets
    landed False, change their own filter gate and get further passes; ``reference_points``
    counts those still unsolved after :data:`MAX_PASSES`, which ran through the reference.
    """
    pts = _check_points(points)
    out, _, n_ref = _solve(inputs, pts)
    return GridOutput(
        pts, inputs.t_s, out["landed"], out["raw"], out["disarm"], out["armed"], n_ref
    )


def run_fast(inputs: DetectorInputs, params: ParamSet) -> DetectorOutput:
    """One point through the fast form, with the filter states (the ``fwland detect`` path)."""
    out, filters, _ = _solve(inputs, (params,), keep_filters=True)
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
