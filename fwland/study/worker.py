"""The worker of a sweep: one simulation point -> compact per-point metrics (issue 5 tiers).

:func:`run_sim_point` runs in a worker process: it draws and flies the run (tier 1, JSBSim),
then per airspeed path the sensors and estimation (tier 2, :mod:`fwland.sensing`), the whole
detector grid at once (tier 3, :func:`fwland.detector.fast.run_grid`) and the metrics
(:func:`fwland.metrics.fast.run_metrics`). It returns a JSON-able record with only the
per-point metric arrays; :func:`outcome_record` is what the run store keeps of a finished task
(also of a failed one: the draw values are recorded either way).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from fwland.core.params import ParamSet, make_params
from fwland.core.trace import Trace
from fwland.detector.fast import run_grid
from fwland.detector.model import point_column
from fwland.metrics.definitions import (
    BOOL_METRICS,
    COUNT_METRICS,
    POINT_METRICS,
    RUN_FLAGS,
    RunMetrics,
)
from fwland.metrics.fast import run_metrics
from fwland.metrics.margin_axes import margin_signals
from fwland.metrics.margins_grid import grid_margins
from fwland.metrics.truth import cycle_dt, truth_at
from fwland.sensing.config import SensorConfig
from fwland.sensing.cycles import build_detector_inputs_paths
from fwland.sim.draws import ScenarioDraw
from fwland.sim.scenarios import draw_scenario
from fwland.sim.simulator import simulate
from fwland.study.evidence_collect import MARGIN_EVENTS, margin_key
from fwland.study.faults import maybe_inject
from fwland.study.plan import SimTask, SweepPlan
from fwland.study.tasks import TaskFailure

#: Measured facts of a flight (its ``events.json`` meta) kept per run in the run store and in
#: ``<airframe>_runs.csv`` as ``fact_<name>``: the rocking after rest, the release and lift-off
#: airspeeds, the touchdown sink rate (nan where the flight has none).
RUN_FACTS: tuple[str, ...] = (
    "rocking_p95_rad_s",
    "release_airspeed_m_s",
    "liftoff_airspeed_m_s",
    "touchdown_sink_m_s",
)


def run_facts(trace: Trace) -> dict[str, float]:
    """The :data:`RUN_FACTS` of a flight, floats (nan where absent)."""
    return {k: float(trace.meta.get(k, float("nan"))) for k in RUN_FACTS}


def metrics_record(m: RunMetrics) -> dict[str, list[float]]:
    """Per-point metric arrays as plain float lists (exact in JSON)."""
    return {name: np.asarray(getattr(m, name), dtype=np.float64).tolist() for name in POINT_METRICS}


def record_metrics(rec: Mapping[str, Any], path: str) -> RunMetrics:
    """Inverse of :func:`metrics_record` for one airspeed path of a run record."""
    arrays = rec["metrics"][path]
    kw: dict[str, Any] = {}
    for name in POINT_METRICS:
        a = np.asarray(arrays[name], dtype=np.float64)
        if name in BOOL_METRICS:
            kw[name] = a.astype(bool)
        elif name in COUNT_METRICS:
            kw[name] = a.astype(np.int64)
        else:
            kw[name] = a
    kw.update({f: bool(rec["flags"][f]) for f in RUN_FLAGS})
    return RunMetrics(**kw)


@functools.lru_cache(maxsize=4)
def _points(
    profile: str,
    base_values: tuple[tuple[str, float], ...],
    names: tuple[str, ...],
    point_values: tuple[tuple[float, ...], ...],
) -> tuple[ParamSet, tuple[ParamSet, ...]]:
    """(base ParamSet, point ParamSets), built once per worker process."""
    base = make_params(profile, dict(base_values))
    points = tuple(base.with_values(dict(zip(names, v, strict=True))) for v in point_values)
    return base, points


def evaluate_trace(
    trace: Trace,
    points: Sequence[ParamSet],
    *,
    sensor: SensorConfig,
    airspeed_path: str,
    profile: str,
    seed: int,
    base: ParamSet | None = None,
) -> RunMetrics:
    """Tiers 2 and 3 on one simulated trace: sensors/estimation -> detector grid -> metrics.

    ``points``: ParamSets of one profile; returns metrics with arrays ``(len(points),)``.
    """
    return evaluate_trace_paths(
        trace,
        points,
        sensor=sensor,
        airspeed_paths=(airspeed_path,),
        profile=profile,
        seed=seed,
        base=base,
    )[airspeed_path]


def evaluate_trace_paths(
    trace: Trace,
    points: Sequence[ParamSet],
    *,
    sensor: SensorConfig,
    airspeed_paths: tuple[str, ...],
    profile: str,
    seed: int,
    base: ParamSet | None = None,
) -> dict[str, RunMetrics]:
    """:func:`evaluate_trace` for several airspeed paths, sharing the sensors that do not
    depend on the path (IMU, velocity, launch input)."""
    metrics, _margins, _airborne = evaluate_run(
        trace,
        points,
        sensor=sensor,
        airspeed_paths=airspeed_paths,
        profile=profile,
        seed=seed,
        base=base,
    )
    return metrics


def evaluate_run(
    trace: Trace,
    points: Sequence[ParamSet],
    *,
    sensor: SensorConfig,
    airspeed_paths: tuple[str, ...],
    profile: str,
    seed: int,
    base: ParamSet | None = None,
    margin_axes: tuple[str, ...] = (),
) -> tuple[dict[str, RunMetrics], dict[str, dict[str, list[float]]], float]:
    """Per airspeed path the metrics and (along ``margin_axes``, threshold axes) the margins of
    every event at every point (:func:`fwland.metrics.margins_grid.grid_margins`), and the
    run's airborne seconds on the detector cycles (its exposure for per-hour rates)."""
    all_inputs = build_detector_inputs_paths(
        trace,
        sensor=sensor,
        airspeed_paths=airspeed_paths,
        profile=profile,
        seed=seed,
        params=base if base is not None else points[0],
    )
    disarm = point_column(points, "COM_DISARM_LAND")
    out: dict[str, RunMetrics] = {}
    margins: dict[str, dict[str, list[float]]] = {}
    airborne_s = 0.0
    for path, inputs in all_inputs.items():
        grid = run_grid(inputs, points)
        truth = truth_at(trace, np.asarray(grid.t_s))
        out[path] = run_metrics(truth, grid, disarm)
        airborne_s = float(np.sum(cycle_dt(truth.t_s)[np.asarray(truth.airborne, bool)]))
        if margin_axes:
            sig = margin_signals(inputs, profile)
            found = grid_margins(sig, truth, points, margin_axes, MARGIN_EVENTS)
            margins[path] = {
                margin_key(e, a): m.tolist() for (e, a), m in found.items() if not np.isnan(m).all()
            }
    return out, margins, airborne_s


def run_sim_point(task: SimTask) -> dict[str, Any]:
    """Simulate one draw, then per airspeed path: sensors -> detector grid -> metrics (and
    margins when the task asks for them)."""
    t0 = time.perf_counter()
    maybe_inject(task.key)
    base, points = _points(task.profile, task.base_values, task.grid_names, task.point_values)
    run = task.run
    draw = task_draw(task)
    trace = simulate(draw, vibration=task.vibration)
    out: dict[str, Any] = {"flags": {}, "metrics": {}, "facts": run_facts(trace)}
    metrics, margins, airborne_s = evaluate_run(
        trace,
        points,
        sensor=task.sensor,
        airspeed_paths=task.airspeed_paths,
        profile=task.profile,
        seed=run.seed,
        base=base,
        margin_axes=task.margin_axes,
    )
    for path, m in metrics.items():
        out["flags"] = {f: bool(getattr(m, f)) for f in RUN_FLAGS}
        out["metrics"][path] = metrics_record(m)
    out["exposure"] = {"airborne_s": airborne_s}
    if task.margin_axes:
        out["margins"] = margins
    out["elapsed_s"] = time.perf_counter() - t0
    return out


def task_draw(task: SimTask) -> ScenarioDraw:
    """The task's scenario draw, its drivers from the task's importance design."""
    run = task.run
    return draw_scenario(run.airframe, run.scenario, run.seed, run.draw_index, design=task.design)


def record_check(plan: SweepPlan) -> Callable[[str, Any], str | None]:
    """``check(key, record)`` for the run store: None if ``record`` is what
    :func:`outcome_record` writes for a run of ``plan``, else what is wrong (a resume reads
    nothing a sweep of this plan did not write)."""
    keys = plan.task_keys()
    n_points = len(plan.points)
    paths = plan.airspeed_paths

    def check(key: str, rec: Any) -> str | None:
        if key not in keys:
            return f"run {key!r} is not a run of this sweep"
        status = rec.get("status")
        if status not in ("ok", "failed"):
            return f"run {key}: status {status!r} is neither 'ok' nor 'failed'"
        draw = rec.get("draw")
        if not isinstance(rec.get("failure_reason"), str) or not isinstance(draw, dict):
            return f"run {key}: no failure_reason text or draw values"
        if any(v is not None and type(v) not in (bool, int, float, str) for v in draw.values()):
            return f"run {key}: a draw value is not a number, true/false or text"
        why = _check_evidence_fields(key, rec, paths, n_points)
        if why:
            return why
        flags, metrics = rec.get("flags"), rec.get("metrics")
        if status == "failed" and flags is None:
            return None
        if not isinstance(flags, dict) or any(type(flags.get(f)) is not bool for f in RUN_FLAGS):
            return f"run {key}: flags missing or not true/false ({', '.join(RUN_FLAGS)})"
        if status == "failed":
            return None
        if not isinstance(metrics, dict):
            return f"run {key}: no metrics"
        for path in paths:
            arrays = metrics.get(path)
            if not isinstance(arrays, dict):
                return f"run {key}: no metrics for the {path} airspeed path"
            for name in POINT_METRICS:
                values = arrays.get(name)
                if not isinstance(values, list) or len(values) != n_points:
                    return (
                        f"run {key}: metric {name} ({path}) is not a list of {n_points} "
                        "numbers, one per parameter point"
                    )
                if not all(type(v) in (int, float) for v in values):
                    return f"run {key}: metric {name} ({path}) holds a value that is not a number"
                if name in BOOL_METRICS and not all(v in (0, 1) for v in values):
                    return f"run {key}: metric {name} ({path}) holds a value other than 0 or 1"
                if name in COUNT_METRICS and not all(0 <= v < 2**53 for v in values):
                    return f"run {key}: metric {name} ({path}) holds an impossible count"
        return None

    return check


def _check_evidence_fields(
    key: str, rec: Mapping[str, Any], paths: Sequence[str], n_points: int
) -> str | None:
    """The importance, exposure and margin fields of a record, when present."""
    imp = rec.get("importance")
    if imp is not None:
        lw = imp.get("log_weight") if isinstance(imp, dict) else None
        if type(lw) not in (int, float) or not isinstance(imp.get("drivers"), dict):
            return f"run {key}: importance without a numeric log_weight and drivers"
    exposure = rec.get("exposure")
    if exposure is not None and (
        not isinstance(exposure, dict) or type(exposure.get("airborne_s")) not in (int, float)
    ):
        return f"run {key}: exposure without a numeric airborne_s"
    margins = rec.get("margins")
    if margins is None:
        return None
    if not isinstance(margins, dict):
        return f"run {key}: margins are not a table per airspeed path"
    for path, cols in margins.items():
        if path not in paths or not isinstance(cols, dict):
            return f"run {key}: margins for an airspeed path {path!r} this sweep does not have"
        for name, values in cols.items():
            if not isinstance(values, list) or len(values) != n_points:
                return f"run {key}: margin {name} ({path}) is not a list of {n_points} numbers"
            if not all(type(v) in (int, float) for v in values):
                return f"run {key}: margin {name} ({path}) holds a value that is not a number"
    return None


def outcome_record(task: SimTask, outcome: Any) -> dict[str, Any]:
    """The run-store record of a finished task (a result dict or a TaskFailure), with its
    draw values, driver values and importance log-weight either way."""
    sd = task_draw(task)
    importance = {"log_weight": sd.log_weight, "drivers": dict(sd.drivers)}
    draw = sd.flat()
    if isinstance(outcome, TaskFailure):
        return {
            "status": "failed",
            "failure_reason": str(outcome),
            "draw": draw,
            "importance": importance,
        }
    return {"status": "ok", "failure_reason": "", "draw": draw, "importance": importance, **outcome}
