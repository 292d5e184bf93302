"""The docs/metrics.md metrics of one run, fast sparse form (the one sweeps use): works on the
landed intervals and disarm events instead of whole ``(n, P)`` masks; equal to
:func:`fwland.metrics.reference.run_metrics_reference`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.arrays import BoolArray, FloatArray, IntArray, sparse_nonzero
from fwland.metrics.definitions import DEFAULT_SETTINGS, GridLike, MetricSettings, RunMetrics
from fwland.metrics.truth import (
    Truth,
    cycle_dt,
    disarm_windows_s,
    grid_masks,
)


@dataclass(frozen=True)
class _Intervals:
    """Landed intervals of all columns: column, first row, one past the last row."""

    col: IntArray
    start: IntArray
    end: IntArray


def _landed_intervals(landed: BoolArray) -> _Intervals:
    n = landed.shape[0]
    rows, cols = sparse_nonzero(landed[1:] != landed[:-1])
    rows = rows + 1
    boot = np.nonzero(landed[0])[0]
    ev_col = np.concatenate([boot, cols]).astype(np.int64)
    ev_row = np.concatenate([np.zeros_like(boot), rows]).astype(np.int64)
    ev_start = np.concatenate([np.ones(boot.size, dtype=bool), landed[rows, cols]])
    order = np.lexsort((ev_row, ev_col))
    ev_col, ev_row, ev_start = ev_col[order], ev_row[order], ev_start[order]
    s = np.nonzero(ev_start)[0]
    nxt = np.minimum(s + 1, max(ev_col.size - 1, 0))
    same = (s + 1 < ev_col.size) & (ev_col[nxt] == ev_col[s]) if s.size else s.astype(bool)
    end = np.where(same, ev_row[nxt] if s.size else 0, n)
    return _Intervals(ev_col[s], ev_row[s], end.astype(np.int64))


def _prefix(weight: FloatArray) -> FloatArray:
    """Cumulative sum with a leading 0: duration in rows [a, b) is ``c[b] - c[a]``."""
    return np.concatenate([[0.0], np.cumsum(weight)])


def _first_event(col: IntArray, row: IntArray, p: int, n: int) -> tuple[IntArray, BoolArray]:
    first = np.full(p, n, dtype=np.int64)
    np.minimum.at(first, col, row)
    return first, first < n


def _any_per_col(col: IntArray, mask: BoolArray, p: int) -> BoolArray:
    return np.bincount(col[mask], minlength=p) > 0


def run_metrics(
    truth: Truth,
    grid: GridLike,
    disarm_land_s: npt.ArrayLike | float = 2.0,
    settings: MetricSettings = DEFAULT_SETTINGS,
) -> RunMetrics:
    """All docs/metrics.md metrics of one run for every grid point (fast, sparse form).

    Works on the landed intervals and disarm events instead of whole ``(n, P)`` masks; equal to
    :func:`run_metrics_reference`. ``grid.landed`` / ``grid.disarm``: ``(n, P)`` bool on
    ``truth.t_s``; ``disarm_land_s``: COM_DISARM_LAND per point, ``(P,)`` or scalar (<= 0: off).
    """
    landed, disarm = grid_masks(truth, grid)
    n, p = landed.shape
    t, dt, air = truth.t_s, cycle_dt(truth.t_s), truth.airborne
    iv = _landed_intervals(landed)
    d_row, d_col = sparse_nonzero(disarm)
    d_col = d_col.astype(np.int64)
    # false landed: intervals begun in the air; the boot state only after the grace time
    cum_air = _prefix(air * dt)
    i_grace = int(np.searchsorted(t, t[0] + settings.boot_grace_s, side="left")) if n else 0
    a0 = np.minimum(np.where(iv.start > 0, iv.start, i_grace), iv.end)
    dur = np.maximum(cum_air[iv.end] - cum_air[a0], 0.0)
    is_false = air[np.minimum(iv.start, n - 1)] if n else np.zeros(0, bool)
    counted = is_false & ((iv.start > 0) | (dur > 0))
    fl_count = np.bincount(iv.col[counted], minlength=p).astype(np.int64)
    fl_total = np.bincount(iv.col[is_false], weights=dur[is_false], minlength=p).astype(float)
    fl_longest = np.zeros(p)
    np.maximum.at(fl_longest, iv.col[is_false], dur[is_false])
    window = disarm_windows_s(disarm_land_s, p, settings)
    false_disarm = _any_per_col(d_col, air[d_row], p) | ((fl_count > 0) & (fl_longest >= window))
    out: dict[str, Any] = {
        "false_landed_count": fl_count,
        "false_landed_total_s": fl_total,
        "false_landed_longest_s": fl_longest,
        "false_disarm": false_disarm,
    }
    out.update(_landing_fast(truth, iv, landed[-1], d_row, d_col, dt, p, settings))
    out.update(_launch_fast(truth, iv, d_row, d_col, p, settings))
    return RunMetrics(
        **truth.flags(),
        **out,
    )


def _landing_fast(
    truth: Truth,
    iv: _Intervals,
    landed_last: BoolArray,
    d_row: IntArray,
    d_col: IntArray,
    dt: FloatArray,
    p: int,
    settings: MetricSettings,
) -> dict[str, Any]:
    t, n = truth.t_s, truth.t_s.shape[0]
    t_ref = truth.t_landing_ref_s
    if not math.isfinite(t_ref):
        nan = np.full(p, np.nan)
        return {
            "landing_delay_s": nan,
            "landing_delay_rest_s": nan.copy(),
            "missed_landing": np.zeros(p, dtype=bool),
            "disarm_delay_s": nan.copy(),
            "false_flying_count": np.zeros(p, dtype=np.int64),
            "false_flying_s": np.zeros(p),
        }
    i_ref = int(np.searchsorted(t, t_ref, side="left"))
    after = iv.end > i_ref
    det, found = _first_event(iv.col[after], np.maximum(iv.start[after], i_ref), p, n)
    t_det = np.where(found, t[np.minimum(det, n - 1)], np.inf)
    horizon = truth.t_rest_s if math.isfinite(truth.t_rest_s) else t_ref
    d_first, d_found = _first_event(d_col[d_row >= i_ref], d_row[d_row >= i_ref], p, n)
    # false flying: parked time after detection that is not landed; landed -> flying edges
    parked = truth.parked
    cum_pk = _prefix(parked * dt)
    det_col = det[iv.col]
    landed_pk = np.maximum(
        cum_pk[iv.end] - cum_pk[np.minimum(np.maximum(iv.start, det_col), iv.end)], 0
    )
    landed_after = np.bincount(iv.col, weights=landed_pk, minlength=p).astype(float)
    ff_s = np.maximum(cum_pk[n] - cum_pk[det] - landed_after, 0.0)
    edge = (iv.end < n) & (iv.end >= det_col)
    edge &= parked[np.minimum(iv.end, n - 1)]
    return {
        "landing_delay_s": np.where(found, t_det - truth.t_touchdown_s, np.nan),
        "landing_delay_rest_s": np.where(found, t_det - truth.t_rest_s, np.nan),
        "missed_landing": ~found | (t_det > horizon + settings.missed_landing_horizon_s),
        "disarm_delay_s": np.where(
            d_found, t[np.minimum(d_first, n - 1)] - truth.t_touchdown_s, np.nan
        ),
        "false_flying_count": np.bincount(iv.col[edge], minlength=p).astype(np.int64),
        "false_flying_s": ff_s,
    }


def _launch_fast(
    truth: Truth,
    iv: _Intervals,
    d_row: IntArray,
    d_col: IntArray,
    p: int,
    settings: MetricSettings,
) -> dict[str, Any]:
    t, n = truth.t_s, truth.t_s.shape[0]
    t_throw, t_rel = truth.t_throw_s, truth.t_release_s
    before_throw = truth.held & (t < t_throw) if math.isfinite(t_throw) else truth.held
    in_hand = truth.held | (t < t_rel) if math.isfinite(t_rel) else truth.held
    edge = iv.end < n
    edge_row = np.minimum(iv.end, n - 1)
    out: dict[str, Any] = {
        "premature_takeoff": _any_per_col(iv.col, edge & before_throw[edge_row], p),
        "disarm_in_hand": _any_per_col(d_col, in_hand[d_row], p),
    }
    if not (math.isfinite(t_throw) and math.isfinite(t_rel)):
        out["takeoff_delay_s"] = np.full(p, np.nan)
        out["missed_takeoff"] = np.zeros(p, dtype=bool)
        return out
    i_th = int(np.searchsorted(t, t_throw, side="left"))
    first = np.full(p, i_th, dtype=np.int64)
    contain = (iv.start <= i_th) & (iv.end > i_th)
    first[iv.col[contain]] = iv.end[contain]
    found = first < n
    delay = np.where(found, t[np.minimum(first, n - 1)] - t_rel, np.nan)
    out["takeoff_delay_s"] = delay
    out["missed_takeoff"] = ~found | (delay > settings.takeoff_horizon_s)
    return out
