"""Detection metrics (SPEC 8): truth + detector grid output -> per-run, per-point numbers.

Pure (numpy only). Everything is vectorised over the ``P`` detector parameter points of one
:func:`fwland.detector.grid.run_grid` call: one run yields :class:`RunMetrics` with arrays
of shape ``(P,)``; :class:`Aggregator` collects runs per group and yields the aggregate table
(SPEC 8: run counts, rates with 95 % Wilson intervals, delay median / p95 / max);
:func:`recommend` picks the safest point and states the rule.

Definitions (times in s, detector cycle times ``t_s``; truth is resampled to them by
:func:`truth_at`, zero-order hold):

- ``landing_delay_s``: first cycle at or after ``t_touchdown_s`` with landed true, minus
  ``t_touchdown_s``; ``landing_delay_rest_s`` the same time minus ``t_rest_s`` (signed). Runs that
  start on the ground (ground_wind) use ``t_rest_s`` as the reference. ``missed_landing``: no
  detection by ``t_rest_s + MetricSettings.missed_landing_horizon_s``. Never detected -> nan.
- ``disarm_delay_s``: first auto-disarm at or after the landing reference minus touchdown.
- ``false_landed``: landed intervals that start while truly airborne (not on ground, not held).
  Duration counts only the airborne cycles of the interval. The landed state PX4 boots with
  (SPEC 2.2) counts when a trace starts airborne and it outlives
  ``MetricSettings.boot_grace_s`` (a detector that never saw the takeoff). ``false_disarm``: an
  auto-disarm while airborne, or a false-landed interval at least as long as the point's
  COM_DISARM_LAND window (the disarm it would cause; 2 s when auto-disarm is off).
- ``takeoff_delay_s``: first flying cycle at or after ``t_throw_s`` minus ``t_release_s``
  (negative when the throw stroke itself is detected). ``missed_takeoff``: none within
  ``takeoff_horizon_s`` of release. ``premature_takeoff``: a landed -> flying transition while
  held, before the throw. ``disarm_in_hand``: an auto-disarm before release.
- ``false_flying``: landed -> flying transitions (and flying time) while parked on the ground
  after the landing was detected (wind on the pitot keeps the motor armed).
- ``failed_launch`` is passed through from the trace; such runs are excluded from every other
  aggregate (SPEC 8: reported as such, not as a detector error).

Quantiles are empirical order statistics (``sorted[ceil(q n) - 1]``), so they never interpolate
and a run that dominates another run point-wise moves every quantile the same way; runs with a
missed detection enter the delay statistics as ``+inf``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from fwland.core.trace import Trace

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

#: Two-sided 95 % normal quantile for the Wilson score interval.
Z_95 = 1.959963984540054


@dataclass(frozen=True)
class MetricSettings:
    """Horizons and grace times of the metric definitions (s)."""

    missed_landing_horizon_s: float = 10.0
    takeoff_horizon_s: float = 5.0
    boot_grace_s: float = 2.0
    #: disarm window for ``false_disarm`` when COM_DISARM_LAND <= 0 (px4-1.18 default, SPEC 2.4)
    reference_disarm_s: float = 2.0


@dataclass(frozen=True)
class Truth:
    """Ground truth on the detector's time base. Arrays ``(n,)``; events in s (nan: none)."""

    t_s: FloatArray
    on_ground: BoolArray
    held: BoolArray
    airborne: BoolArray
    t_touchdown_s: float = math.nan
    t_rest_s: float = math.nan
    t_throw_s: float = math.nan
    t_release_s: float = math.nan
    failed_launch: bool = False

    @property
    def t_landing_ref_s(self) -> float:
        """Touchdown; for a run that starts on the ground, rest (or the first sample if the
        vehicle never settles, e.g. rocked by gusts); nan if neither."""
        if math.isfinite(self.t_touchdown_s):
            return self.t_touchdown_s
        if self.on_ground.size and bool(self.on_ground[0]):
            return self.t_rest_s if math.isfinite(self.t_rest_s) else float(self.t_s[0])
        return math.nan

    def flags(self) -> dict[str, Any]:
        """Run-level subsets (:data:`RUN_FLAGS`); failed launches belong to none of them."""
        ok = not self.failed_launch
        return {
            "has_touchdown": ok and math.isfinite(self.t_touchdown_s),
            "has_rest": ok and math.isfinite(self.t_rest_s) and math.isfinite(self.t_landing_ref_s),
            "has_landing": ok and math.isfinite(self.t_landing_ref_s),
            "has_launch": ok and math.isfinite(self.t_release_s),
            "failed_launch": self.failed_launch,
        }


#: Run-level flags of :class:`RunMetrics`, in report column order.
RUN_FLAGS: tuple[str, ...] = (
    "has_touchdown",
    "has_rest",
    "has_landing",
    "has_launch",
    "failed_launch",
)


def truth_at(trace: Trace, t_s: npt.ArrayLike) -> Truth:
    """Resample the truth columns of ``trace`` to times ``t_s`` (last sample at or before)."""
    t = np.asarray(t_s, dtype=np.float64)
    idx = np.clip(np.searchsorted(trace.t_s, t, side="right") - 1, 0, trace.n - 1)
    return Truth(
        t_s=t,
        on_ground=trace.on_ground[idx],
        held=trace.held[idx],
        airborne=trace.airborne[idx],
        t_touchdown_s=trace.t_touchdown_s,
        t_rest_s=trace.t_rest_s,
        t_throw_s=trace.t_throw_s,
        t_release_s=trace.t_release_s,
        failed_launch=trace.failed_launch,
    )


class GridLike(Protocol):
    """What the metrics read from a detector GridOutput: arrays ``(n, P)`` and ``t_s (n,)``."""

    @property
    def t_s(self) -> Any: ...
    @property
    def landed(self) -> Any: ...
    @property
    def disarm(self) -> Any: ...


@dataclass(frozen=True)
class RunMetrics:
    """Metrics of one run at ``P`` parameter points (arrays ``(P,)``) plus run-level flags."""

    landing_delay_s: FloatArray
    landing_delay_rest_s: FloatArray
    missed_landing: BoolArray
    disarm_delay_s: FloatArray
    false_landed_count: IntArray
    false_landed_total_s: FloatArray
    false_landed_longest_s: FloatArray
    false_disarm: BoolArray
    false_flying_count: IntArray
    false_flying_s: FloatArray
    takeoff_delay_s: FloatArray
    missed_takeoff: BoolArray
    premature_takeoff: BoolArray
    disarm_in_hand: BoolArray
    has_touchdown: bool = False
    has_rest: bool = False
    has_landing: bool = False
    has_launch: bool = False
    failed_launch: bool = False
    extra: Mapping[str, float] = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        return int(self.landing_delay_s.shape[0])


#: Per-point metric names in report column order (fields of RunMetrics that are arrays).
POINT_METRICS: tuple[str, ...] = tuple(
    f.name for f in fields(RunMetrics) if f.name not in (*RUN_FLAGS, "extra")
)
#: Per-point flags (bool arrays) and counts (int arrays) among POINT_METRICS; the rest float.
BOOL_METRICS: frozenset[str] = frozenset(
    {"missed_landing", "false_disarm", "missed_takeoff", "premature_takeoff", "disarm_in_hand"}
)
COUNT_METRICS: frozenset[str] = frozenset({"false_landed_count", "false_flying_count"})


def _first_at_or_after(mask: BoolArray, i0: int) -> tuple[IntArray, BoolArray]:
    """Index of the first True at row >= i0 per column, and whether one exists."""
    n, p = mask.shape
    if i0 >= n:
        return np.zeros(p, dtype=np.int64), np.zeros(p, dtype=bool)
    sub = mask[i0:]
    found: BoolArray = np.asarray(sub.any(axis=0), dtype=bool)
    return (i0 + np.argmax(sub, axis=0)).astype(np.int64), found


def _cycle_dt(t_s: FloatArray) -> FloatArray:
    """Duration each cycle stands for: t[i+1] - t[i]; the last one the median step."""
    if t_s.size < 2:
        return np.zeros_like(t_s)
    d = np.diff(t_s)
    return np.append(d, np.median(d))


def _time_of(t_s: FloatArray, idx: IntArray, found: BoolArray, ref: float) -> FloatArray:
    out = np.full(idx.shape, np.nan)
    out[found] = t_s[idx[found]] - ref
    return out


def _interval_starts(landed: BoolArray) -> BoolArray:
    starts = np.zeros_like(landed)
    starts[0] = landed[0]
    starts[1:] = landed[1:] & ~landed[:-1]
    return starts


def _false_landed(
    landed: BoolArray, truth: Truth, dt: FloatArray, settings: MetricSettings
) -> tuple[IntArray, FloatArray, FloatArray]:
    """Count, total and longest airborne duration of landed intervals begun in the air."""
    n, p = landed.shape
    air = truth.airborne[:, None]
    starts = _interval_starts(landed)
    false_start = starts & air
    rows = np.arange(n)[:, None]
    last_start = np.maximum.accumulate(np.where(starts, rows, 0), axis=0)
    in_false = landed & np.take_along_axis(false_start, last_start, axis=0)
    weight = np.where(in_false & air, dt[:, None], 0.0)
    boot = landed[0] & bool(truth.airborne[0]) & (last_start == 0) & in_false
    grace = truth.t_s < truth.t_s[0] + settings.boot_grace_s
    weight[boot & grace[:, None]] = 0.0
    cum = np.cumsum(weight, axis=0)
    before = cum - weight
    so_far = cum - np.take_along_axis(before, last_start, axis=0)
    so_far[~in_false] = 0.0
    longest = so_far.max(axis=0) if n else np.zeros(p)
    total = weight.sum(axis=0)
    count = false_start[1:].sum(axis=0).astype(np.int64)
    boot_counted = (weight * boot).sum(axis=0) > 0
    count += boot_counted.astype(np.int64)
    return count, total, longest


def _landing(
    landed: BoolArray, disarm: BoolArray, truth: Truth, settings: MetricSettings
) -> dict[str, Any]:
    t = truth.t_s
    p = landed.shape[1]
    t_ref = truth.t_landing_ref_s
    nan = np.full(p, np.nan)
    if not math.isfinite(t_ref):
        return {
            "landing_delay_s": nan,
            "landing_delay_rest_s": nan.copy(),
            "missed_landing": np.zeros(p, dtype=bool),
            "disarm_delay_s": nan.copy(),
            "i_detect": np.full(p, t.size, dtype=np.int64),
        }
    i_ref = int(np.searchsorted(t, t_ref, side="left"))
    idx, found = _first_at_or_after(landed, i_ref)
    t_det = np.where(found, t[np.minimum(idx, t.size - 1)], np.inf)
    horizon = truth.t_rest_s if math.isfinite(truth.t_rest_s) else t_ref
    missed = ~found | (t_det > horizon + settings.missed_landing_horizon_s)
    missed |= _flying_parked_at_end(landed, truth)
    didx, dfound = _first_at_or_after(disarm, i_ref)
    return {
        "landing_delay_s": _time_of(t, idx, found, truth.t_touchdown_s),
        "landing_delay_rest_s": _time_of(t, idx, found, truth.t_rest_s),
        "missed_landing": missed,
        "disarm_delay_s": _time_of(t, didx, dfound, truth.t_touchdown_s),
        "i_detect": np.where(found, idx, t.size),
    }


def _flying_parked_at_end(landed: BoolArray, truth: Truth) -> BoolArray:
    """Parked on the ground at the end of the run but not landed (the motor stays armed)."""
    last = np.asarray(landed)[-1] if np.ndim(landed) == 2 else np.asarray(landed)
    parked = bool(truth.on_ground[-1]) and not bool(truth.held[-1])
    return parked & ~last


def _false_flying(
    landed: BoolArray, truth: Truth, dt: FloatArray, i_detect: IntArray
) -> tuple[IntArray, FloatArray]:
    """Flying detections while parked on the ground after the landing was detected."""
    rows = np.arange(landed.shape[0])[:, None]
    parked = (truth.on_ground & ~truth.held)[:, None] & (rows >= i_detect[None, :])
    flying = ~landed & parked
    edges = np.zeros_like(landed)
    edges[1:] = landed[:-1] & ~landed[1:]
    count = (edges & parked).sum(axis=0).astype(np.int64)
    return count, (flying * dt[:, None]).sum(axis=0)


def _launch(
    landed: BoolArray, disarm: BoolArray, truth: Truth, settings: MetricSettings
) -> dict[str, Any]:
    t = truth.t_s
    p = landed.shape[1]
    t_throw, t_rel = truth.t_throw_s, truth.t_release_s
    before_throw = truth.held & (t < t_throw) if math.isfinite(t_throw) else truth.held
    to_flying = np.zeros_like(landed)
    to_flying[1:] = landed[:-1] & ~landed[1:]
    premature = (to_flying & before_throw[:, None]).any(axis=0)
    in_hand = truth.held | (t < t_rel) if math.isfinite(t_rel) else truth.held
    disarm_in_hand = (disarm & in_hand[:, None]).any(axis=0)
    if not (math.isfinite(t_throw) and math.isfinite(t_rel)):
        return {
            "takeoff_delay_s": np.full(p, np.nan),
            "missed_takeoff": np.zeros(p, dtype=bool),
            "premature_takeoff": premature,
            "disarm_in_hand": disarm_in_hand,
        }
    idx, found = _first_at_or_after(~landed, int(np.searchsorted(t, t_throw, side="left")))
    delay = _time_of(t, idx, found, t_rel)
    missed = ~found | (delay > settings.takeoff_horizon_s)
    return {
        "takeoff_delay_s": delay,
        "missed_takeoff": missed,
        "premature_takeoff": premature,
        "disarm_in_hand": disarm_in_hand,
    }


def run_metrics_reference(
    truth: Truth,
    grid: GridLike,
    disarm_land_s: npt.ArrayLike | float = 2.0,
    settings: MetricSettings = MetricSettings(),
) -> RunMetrics:
    """All SPEC 8 metrics of one run for every grid point: dense reference form.

    Reads like the definitions (whole ``(n, P)`` masks); :func:`run_metrics` is the fast form
    used by sweeps (tested equal). ``grid.landed`` / ``grid.disarm``: ``(n, P)`` bool on
    ``truth.t_s`` (same length ``n``); ``disarm_land_s``: COM_DISARM_LAND per point, ``(P,)``
    or scalar (s, <= 0: off).
    """
    landed = np.asarray(grid.landed, dtype=bool)
    disarm = np.asarray(grid.disarm, dtype=bool)
    if landed.ndim != 2 or landed.shape[0] != truth.t_s.shape[0] or disarm.shape != landed.shape:
        raise ValueError(
            f"grid.landed {landed.shape} / grid.disarm {disarm.shape} must be (n, P) with "
            f"n = len(truth.t_s) = {truth.t_s.shape[0]}"
        )
    p = landed.shape[1]
    dt = _cycle_dt(truth.t_s)
    land = _landing(landed, disarm, truth, settings)
    fl_count, fl_total, fl_longest = _false_landed(landed, truth, dt, settings)
    ff_count, ff_s = _false_flying(landed, truth, dt, land.pop("i_detect"))
    window = np.broadcast_to(np.asarray(disarm_land_s, dtype=np.float64), (p,))
    window = np.where(window > 0, window, settings.reference_disarm_s)
    false_disarm = (disarm & truth.airborne[:, None]).any(axis=0) | (
        (fl_count > 0) & (fl_longest >= window)
    )
    return RunMetrics(
        false_landed_count=fl_count,
        false_landed_total_s=fl_total,
        false_landed_longest_s=fl_longest,
        false_disarm=false_disarm,
        false_flying_count=ff_count,
        false_flying_s=ff_s,
        **truth.flags(),
        **land,
        **_launch(landed, disarm, truth, settings),
    )


@dataclass(frozen=True)
class _Intervals:
    """Landed intervals of all columns: column, first row, one past the last row."""

    col: IntArray
    start: IntArray
    end: IntArray


def _landed_intervals(landed: BoolArray) -> _Intervals:
    n = landed.shape[0]
    rows, cols = np.nonzero(landed[1:] != landed[:-1])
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
    settings: MetricSettings = MetricSettings(),
) -> RunMetrics:
    """All SPEC 8 metrics of one run for every grid point (fast, sparse form).

    Works on the landed intervals and disarm events instead of whole ``(n, P)`` masks; equal to
    :func:`run_metrics_reference`. ``grid.landed`` / ``grid.disarm``: ``(n, P)`` bool on
    ``truth.t_s``; ``disarm_land_s``: COM_DISARM_LAND per point, ``(P,)`` or scalar (<= 0: off).
    """
    landed = np.asarray(grid.landed, dtype=bool)
    disarm = np.asarray(grid.disarm, dtype=bool)
    n = truth.t_s.shape[0]
    if landed.ndim != 2 or landed.shape[0] != n or disarm.shape != landed.shape:
        raise ValueError(
            f"grid.landed {landed.shape} / grid.disarm {disarm.shape} must be (n, P) with "
            f"n = len(truth.t_s) = {n}"
        )
    p = landed.shape[1]
    t, dt, air = truth.t_s, _cycle_dt(truth.t_s), truth.airborne
    iv = _landed_intervals(landed)
    d_row, d_col = np.nonzero(disarm)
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
    window = np.broadcast_to(np.asarray(disarm_land_s, dtype=np.float64), (p,))
    window = np.where(window > 0, window, settings.reference_disarm_s)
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
    parked = truth.on_ground & ~truth.held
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
        "missed_landing": ~found
        | (t_det > horizon + settings.missed_landing_horizon_s)
        | _flying_parked_at_end(landed_last, truth),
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


def wilson_interval(k: npt.ArrayLike, n: npt.ArrayLike, z: float = Z_95) -> tuple[Any, Any]:
    """95 % Wilson score interval (lo, hi) for k successes in n trials (nan where n == 0)."""
    k_ = np.asarray(k, dtype=np.float64)
    n_ = np.asarray(n, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        phat = k_ / n_
        denom = 1.0 + z * z / n_
        centre = (phat + z * z / (2 * n_)) / denom
        half = z * np.sqrt(phat * (1 - phat) / n_ + z * z / (4 * n_ * n_)) / denom
        lo = np.where(n_ > 0, np.clip(centre - half, 0.0, 1.0), np.nan)
        hi = np.where(n_ > 0, np.clip(centre + half, 0.0, 1.0), np.nan)
    lo = np.where(k_ == 0, 0.0, lo) * np.where(n_ > 0, 1.0, np.nan)
    hi = np.where(k_ == n_, 1.0, hi) * np.where(n_ > 0, 1.0, np.nan)
    return lo, hi


def order_statistic(values: npt.ArrayLike, q: float) -> FloatArray:
    """Empirical quantile along axis 0: ``sorted[ceil(q R) - 1]`` (nan for R == 0)."""
    v = np.asarray(values, dtype=np.float64)
    r = v.shape[0]
    if r == 0:
        return np.full(v.shape[1:], np.nan)
    k = min(max(math.ceil(q * r) - 1, 0), r - 1)
    return np.asarray(np.sort(v, axis=0)[k], dtype=np.float64)


#: (delay metric, run subset) in aggregate column order; nan (never detected) counts as +inf.
DELAY_STATS: tuple[tuple[str, str], ...] = (
    ("landing_delay_s", "touchdown"),
    ("landing_delay_rest_s", "rest"),
    ("disarm_delay_s", "touchdown"),
    ("takeoff_delay_s", "launch"),
)
#: (rate name, per-run flag source, run subset) in aggregate column order.
RATE_STATS: tuple[tuple[str, str, str], ...] = (
    ("missed_landing", "missed_landing", "landing"),
    ("false_landed", "false_landed_count", "valid"),
    ("false_disarm", "false_disarm", "valid"),
    ("false_flying", "false_flying_count", "landing"),
    ("missed_takeoff", "missed_takeoff", "launch"),
    ("premature_takeoff", "premature_takeoff", "launch"),
    ("disarm_in_hand", "disarm_in_hand", "launch"),
)
#: Run subsets the statistics are taken over (RunMetrics flags; "valid": not a failed launch).
SUBSETS: tuple[str, ...] = ("touchdown", "rest", "landing", "launch", "valid")
#: Maxima reported over the valid runs.
MAX_STATS: tuple[str, ...] = ("false_landed_longest_s", "false_landed_total_s", "false_flying_s")


def aggregate_columns() -> tuple[str, ...]:
    """Aggregate column names in report order (all are ``(P,)`` arrays in :meth:`table`)."""
    cols = ["runs_n", "touchdown_runs_n", "landing_runs_n", "launch_runs_n", "failed_launch_n"]
    cols += ["failed_launch_rate", "failed_launch_rate_lo", "failed_launch_rate_hi"]
    for name, _src, _sub in RATE_STATS:
        cols += [f"{name}_n", f"{name}_rate", f"{name}_rate_lo", f"{name}_rate_hi"]
    for name, _sub in DELAY_STATS:
        stem = name.removesuffix("_s")
        cols += [f"{stem}_median_s", f"{stem}_p95_s", f"{stem}_max_s"]
    cols += [f"{name.removesuffix('_s')}_max_s" for name in MAX_STATS]
    return tuple(cols)


class Aggregator:
    """Collects :class:`RunMetrics` of one group (e.g. airframe x scenario) over runs.

    Rates and maxima are kept as running sums / maxima (``O(P)``); only the delay metrics are
    stored per run (``len(DELAY_STATS) x P`` floats), as quantiles need them.
    :meth:`combined` aggregates several groups (e.g. all scenarios) without copying.
    """

    def __init__(self, n_points: int) -> None:
        self.n_points = n_points
        self.runs_n = 0
        self.failed_launch_n = 0
        self.subset_n = dict.fromkeys(SUBSETS, 0)
        self._hits = {name: np.zeros(n_points) for name, _src, _sub in RATE_STATS}
        self._max = {name: np.full(n_points, -np.inf) for name in MAX_STATS}
        self._delays: dict[str, list[FloatArray]] = {name: [] for name, _sub in DELAY_STATS}

    def add(self, m: RunMetrics) -> None:
        """Add one run (its arrays must have ``n_points`` entries)."""
        if m.n_points != self.n_points:
            raise ValueError(f"run has {m.n_points} points, aggregator {self.n_points}")
        self.runs_n += 1
        self.failed_launch_n += int(m.failed_launch)
        member = {
            "touchdown": m.has_touchdown,
            "rest": m.has_rest,
            "landing": m.has_landing,
            "launch": m.has_launch,
            "valid": not m.failed_launch,
        }
        for sub, inside in member.items():
            self.subset_n[sub] += int(inside)
        for name, src, sub in RATE_STATS:
            if member[sub]:
                self._hits[name] += np.asarray(getattr(m, src)) > 0
        if member["valid"]:
            for name in MAX_STATS:
                self._max[name] = np.maximum(self._max[name], getattr(m, name))
        for name, sub in DELAY_STATS:
            if member[sub]:
                self._delays[name].append(np.asarray(getattr(m, name), dtype=np.float64))

    @classmethod
    def combined(cls, parts: Sequence[Aggregator]) -> Aggregator:
        """One aggregator over the runs of all ``parts`` (same ``n_points``)."""
        out = cls(parts[0].n_points if parts else 0)
        for a in parts:
            out.runs_n += a.runs_n
            out.failed_launch_n += a.failed_launch_n
            for sub in out.subset_n:
                out.subset_n[sub] += a.subset_n[sub]
            for name in out._hits:
                out._hits[name] = out._hits[name] + a._hits[name]
            for name in out._max:
                out._max[name] = np.maximum(out._max[name], a._max[name])
            for name in out._delays:
                out._delays[name].extend(a._delays[name])
        return out

    def table(self) -> dict[str, FloatArray]:
        """Aggregate columns (see :func:`aggregate_columns`), each ``(P,)``."""
        p = self.n_points

        def full(v: float) -> FloatArray:
            return np.full(p, float(v))

        out: dict[str, FloatArray] = {"runs_n": full(self.runs_n)}
        out["touchdown_runs_n"] = full(self.subset_n["touchdown"])
        out["landing_runs_n"] = full(self.subset_n["landing"])
        out["launch_runs_n"] = full(self.subset_n["launch"])
        out["failed_launch_n"] = full(self.failed_launch_n)
        attempts = out["launch_runs_n"] + out["failed_launch_n"]
        self._rate(out, "failed_launch", out["failed_launch_n"], attempts)
        for name, _src, sub in RATE_STATS:
            self._rate(out, name, self._hits[name].copy(), full(self.subset_n[sub]))
        for name, _sub in DELAY_STATS:
            rows = self._delays[name]
            vals = np.stack(rows) if rows else np.zeros((0, p))
            all_nan = np.isnan(vals).all(axis=0)
            vals = np.where(np.isnan(vals), np.inf, vals)
            stem = name.removesuffix("_s")
            # a point with auto-disarm off has no disarm at all: nan, not "never"
            off = all_nan & (name == "disarm_delay_s")
            for q, label in ((0.5, "median"), (0.95, "p95"), (1.0, "max")):
                out[f"{stem}_{label}_s"] = np.where(off, np.nan, order_statistic(vals, q))
        for name in MAX_STATS:
            mx = self._max[name] if self.subset_n["valid"] else full(np.nan)
            out[f"{name.removesuffix('_s')}_max_s"] = mx
        return {c: out[c] for c in aggregate_columns()}

    @staticmethod
    def _rate(out: dict[str, FloatArray], name: str, k: FloatArray, n: FloatArray) -> None:
        lo, hi = wilson_interval(k, n)
        with np.errstate(invalid="ignore", divide="ignore"):
            out[f"{name}_rate"] = np.where(n > 0, k / np.where(n > 0, n, 1.0), np.nan)
        out[f"{name}_n"] = k
        out[f"{name}_rate_lo"] = lo
        out[f"{name}_rate_hi"] = hi


#: The recommendation rule, stated in every report (SPEC 8).
RECOMMENDATION_RULE = (
    "safest setting: among grid points with zero observed false disarms in the air, zero "
    "premature takeoffs in hand and zero disarms in hand over all runs of the airframe, the "
    "lowest p95 landing delay from touchdown over the approach runs (a missed landing counts "
    "as infinite); ties go to the lower missed-landing rate (all runs with a landing), then the "
    "lower false-landed rate, then the lower p95 takeoff delay, then the point closest to the "
    "PX4 default (range-normalised), then grid order"
)
#: Used instead when no grid point qualifies.
FALLBACK_RULE = (
    "no grid point had zero false disarms, premature takeoffs and disarms in hand (events no "
    "setting of the swept parameters prevents); chose the fewest such events, then the "
    "lowest p95 landing delay over the approach runs, then the same tie-breaks"
)


@dataclass(frozen=True)
class Recommendation:
    """The chosen grid point (index into the point list) and the rule that chose it."""

    index: int
    rule: str
    qualified: bool
    n_qualified: int


def recommend(
    table: Mapping[str, npt.ArrayLike],
    point_values: npt.ArrayLike,
    default_values: Sequence[float] | None = None,
    delay_table: Mapping[str, npt.ArrayLike] | None = None,
) -> Recommendation:
    """Pick the safest point from an aggregate table (scenario "all" of one airframe).

    ``delay_table`` (default ``table``): where the p95 landing delay comes from (the approach
    scenario's table). ``point_values``: ``(P, k)`` values of the swept parameters;
    ``default_values``: ``(k,)`` PX4 defaults (for the distance tie-break). Deterministic: a
    total order ending in the index.
    """
    col = {k: np.asarray(v, dtype=np.float64) for k, v in table.items()}
    delay_src = delay_table if delay_table is not None else table
    p95_all = np.asarray(delay_src["landing_delay_p95_s"], dtype=np.float64)
    pts = np.asarray(point_values, dtype=np.float64).reshape(len(col["runs_n"]), -1)
    bad = col["false_disarm_n"] + col["premature_takeoff_n"] + col["disarm_in_hand_n"]
    qualified = bad == 0
    if default_values is None or pts.shape[1] == 0:
        dist = np.zeros(len(pts))
    else:
        span = np.ptp(pts, axis=0)
        span = np.where(span > 0, span, 1.0)
        dist = np.abs((pts - np.asarray(default_values, dtype=np.float64)) / span).sum(axis=1)

    def key(i: int) -> tuple[float, ...]:
        return (
            float(bad[i]) if not qualified.any() else 0.0,
            _nan_last(p95_all[i]),
            _nan_last(col["missed_landing_rate"][i]),
            _nan_last(col["false_landed_rate"][i]),
            _nan_last(col["takeoff_delay_p95_s"][i]),
            float(np.round(dist[i], 9)),
            float(i),
        )

    candidates = [i for i in range(len(pts)) if qualified[i]] or list(range(len(pts)))
    best = min(candidates, key=key)
    rule = RECOMMENDATION_RULE if qualified.any() else FALLBACK_RULE
    return Recommendation(best, rule, bool(qualified.any()), int(qualified.sum()))


def _nan_last(x: float) -> float:
    return math.inf if math.isnan(x) else float(x)
