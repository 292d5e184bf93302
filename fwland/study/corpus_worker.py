"""One log of a corpus run (``fwland logs``), in a worker process: the replay of the detector PX4
ran on its vehicle (:func:`fwland.logs.dispatch.replay_log`), the grid of parameter points
evaluated on the same inputs with the fast form, and the sweep's metrics of every point
against what PX4 decided in the flight (:mod:`fwland.study.corpus_metrics`).

:func:`run_log_task` is a pure function of its :class:`LogTask` (the log's bytes and the
options), so the result does not depend on the executor or the number of workers. A log that
cannot be replayed (corrupt, truncated, not a flight log, a vehicle neither detector runs on, a
swept parameter its release does not have) comes back as ``status = "skipped"`` with the
one-line reason; the caller lists it.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fwland.core.errors import FwlandError
from fwland.core.grid import grid_points, validate_grid
from fwland.core.params import ParamSet, canonical_name, make_params
from fwland.detector.fast import run_grid
from fwland.detector.mc_fast import run_mc_grid
from fwland.logs import ulog
from fwland.logs.dispatch import detector_for, replay_log
from fwland.logs.mc_files import summary_counts
from fwland.logs.mc_replay import McReplayResult, landed_reference
from fwland.logs.replay import ReplayResult
from fwland.logs.topics import LogReference, Substitution
from fwland.logs.vehicle import VehicleKind, classify
from fwland.study.corpus_metrics import log_run_metrics, log_truth

#: The detectors a corpus run reports separately (different parameters).
DETECTORS = ("fixed-wing", "multicopter")


@dataclass(frozen=True)
class LogTask:
    """One log and the options of its replay (picklable: plain tuples).

    ``path``: where to read it; ``name``: its path relative to the input (every output names it
    so). Per detector (``fixed-wing``, ``multicopter``): ``profiles`` (``auto`` or a name),
    ``overrides`` (``--set``), ``grids`` (``--grid`` axes, name -> values).
    """

    path: str
    name: str
    vehicle: str = "auto"
    profiles: tuple[tuple[str, str], ...] = ()
    overrides: tuple[tuple[str, tuple[tuple[str, float], ...]], ...] = ()
    grids: tuple[tuple[str, tuple[tuple[str, tuple[float, ...]], ...]], ...] = ()
    tolerance_s: float = 0.3
    allow_truncated: bool = False

    def option(self, field: str, detector: str) -> Any:
        return dict(getattr(self, field)).get(detector, "auto" if field == "profiles" else ())


def sha256_of(path: str | Path) -> tuple[str, int]:
    """The file's SHA-256 (hex) and size in bytes."""
    h = hashlib.sha256()
    n = 0
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
            n += len(block)
    return h.hexdigest(), n


def run_log_task(task: LogTask) -> dict[str, Any]:
    """Replay one log and measure every point (module docstring); a plain, picklable record."""
    record: dict[str, Any] = {"name": task.name, "status": "skipped", "reason": "", "detector": ""}
    try:
        record["sha256"], record["bytes"] = sha256_of(task.path)
    except OSError as exc:
        record["sha256"], record["bytes"] = "", 0
        record["reason"] = f"cannot read the file: {exc.strerror}"
        return record
    try:
        record.update(_replay(task))
    except FwlandError as exc:
        reason = " ".join(str(exc).replace(task.path, task.name).split())
        record["reason"] = reason.removeprefix(f"{task.name}: ")  # the table names the log
    return record


def _replay(task: LogTask) -> dict[str, Any]:
    raw = ulog.read_raw(task.path, allow_truncated=task.allow_truncated)
    kind = classify(raw.tables, raw.params, sitl=raw.sitl)
    detector = detector_for(kind, task.vehicle, "auto")
    res = replay_log(
        task.path,
        vehicle=task.vehicle,
        profile=task.option("profiles", detector),
        overrides=dict(task.option("overrides", detector)),
        tolerance_s=task.tolerance_s,
        raw=raw,
    )
    axes_given = {n: tuple(v) for n, v in task.option("grids", detector)}
    try:
        axes = validate_grid(axes_given, res.profile.name) if axes_given else {}
    except FwlandError as exc:
        raise FwlandError(f"--grid does not fit this log's profile: {exc}") from exc
    points, kinds = corpus_points(res.params, axes)
    view = _mc_view(res, points) if isinstance(res, McReplayResult) else _fw_view(res, points)
    lt = log_truth(view["t_s"], view["logged"], view["ref"], res.tolerance_s)
    window = [p["COM_DISARM_LAND"] for p in points]
    metrics = log_run_metrics(lt, view["landed"], view["disarm"], window)
    names = list(axes)
    return {
        "status": "ok",
        "detector": detector,
        "profile": res.profile.name,
        "grid": {n: list(v) for n, v in axes.items()},
        "point_kinds": kinds,
        "point_values": [[float(p[n]) for n in names] for p in points],
        "metrics": metrics,
        "row": _row(task.name, res, view, lt, metrics, detector, kind),
        "substitutions": [
            {"input": s.input, "used": s.used, "assumed": s.assumed, "cost": s.cost}
            for s in view["substitutions"]
        ],
        "notes": [" ".join(n.replace(task.path, task.name).split()) for n in res.notes],
    }


def corpus_points(
    params: ParamSet, axes: Mapping[str, Sequence[float]]
) -> tuple[tuple[ParamSet, ...], tuple[str, ...]]:
    """The points every log is evaluated at: the grid (first axis slowest), then ``default``
    (the swept parameters at the profile's PX4 defaults, the rest as replayed), then
    ``replay`` (the log's own values and ``--set``); without a grid, ``replay`` only."""
    if not axes:
        return (params,), ("replay",)
    defaults = make_params(params.profile)
    default = params.with_values({n: defaults[canonical_name(n, params.profile)] for n in axes})
    grid = grid_points(params, axes)
    return (*grid, default, params), (*(["grid"] * len(grid)), "default", "replay")


def _fw_view(res: ReplayResult, points: Sequence[ParamSet]) -> dict[str, Any]:
    g = run_grid(res.inputs, points)
    rows = [(m.kind, m.logged_s, m.replay_s, m.ok) for m in res.matches]
    n_log = len(res.log.reference.transitions)
    return {
        "t_s": np.asarray(res.inputs.t_s),
        "logged": res.logged_landed,
        "ref": res.log.reference,
        "landed": g.landed,
        "disarm": g.disarm,
        "rows": rows,
        "counts": {
            "logged": n_log,
            "reproduced": sum(1 for m in res.matches if m.ok and m.logged_s is not None),
            "extra": sum(1 for m in res.matches if m.cause.startswith("extra")),
        },
        "disarms": [(d.t_s, d.how) for d in res.log.reference.disarms],
        "replay_disarms": list(np.asarray(res.output.t_s)[np.asarray(res.output.disarm, bool)]),
        "substitutions": res.substitutions,
        "version": res.log.meta.version_text,
        "rate_hz": res.profile.rate_hz,
    }


def _mc_view(res: McReplayResult, points: Sequence[ParamSet]) -> dict[str, Any]:
    g = run_mc_grid(res.inputs, points, res.start.start)
    t_log = np.asarray(res.t_log_s)
    ref: LogReference = landed_reference(res.reference, res.start_us, float(t_log[0]))
    idx = np.searchsorted(ref.t_s, t_log, side="right") - 1
    init = np.nan if ref.initial_landed is None else float(ref.initial_landed)
    logged = np.where(idx >= 0, ref.landed[np.maximum(idx, 0)], init)
    change = {"1->0": "takeoff", "0->1": "landing"}
    rows = [
        (change[m.change], m.logged_s, m.replay_s, m.ok) for m in res.matches if m.stage == "landed"
    ]
    c = summary_counts(res)
    subs: tuple[Substitution, ...] = res.log_topics.substitutions
    return {
        "t_s": t_log,
        "logged": logged,
        "ref": ref,
        "landed": g.landed,
        "disarm": g.disarm,
        "rows": rows,
        "counts": {"logged": c["logged"], "reproduced": c["reproduced"], "extra": c["extra"]},
        "disarms": [(d.t_s, d.how) for d in res.reference.disarms],
        "replay_disarms": list(t_log[np.asarray(res.output.disarm, bool)]),
        "substitutions": subs,
        "version": res.meta.version_text,
        "rate_hz": res.clock.rate_hz,
    }


def _pair(rows: Sequence[tuple[str, Any, Any, bool]], kind: str, t_logged: float) -> float:
    """The reconstructed time matched to the logged ``kind`` at ``t_logged`` (nan: none)."""
    for k, lg, rp, _ok in rows:
        if (
            k == kind
            and lg is not None
            and math.isclose(lg, t_logged, abs_tol=1e-6)
            and rp is not None
        ):
            return float(rp)
    return math.nan


def _row(
    name: str,
    res: ReplayResult | McReplayResult,
    view: Mapping[str, Any],
    lt: Any,
    metrics: Any,
    detector: str,
    vehicle: VehicleKind,
) -> dict[str, Any]:
    """The per-log table's row: the replay at the log's own parameters (the last point)."""
    t_to, t_ld = lt.t_takeoff_s, lt.t_landing_s
    r_to = _pair(view["rows"], "takeoff", t_to) if math.isfinite(t_to) else math.nan
    r_ld = _pair(view["rows"], "landing", t_ld) if math.isfinite(t_ld) else math.nan
    disarms = view["disarms"]
    replay_disarms = view["replay_disarms"]
    lg_d = disarms[0][0] if disarms else math.nan
    rp_d = float(replay_disarms[0]) if replay_disarms else math.nan
    trs = view["ref"].transitions
    last = -1
    subs = view["substitutions"]
    return {
        "log": name,
        "detector": detector,
        "vehicle": vehicle.kind,
        "vehicle_evidence": vehicle.evidence,
        "px4_version": view["version"],
        "profile": res.profile.name,
        "rate_hz": float(view["rate_hz"]),
        "reference": view["ref"].source,
        "substitutions_n": len(subs),
        "substitutions": " | ".join(f"{s.input}: {s.used.split(' (')[0]}" for s in subs),
        "logged_takeoffs_n": sum(1 for tr in trs if not tr.landed),
        "logged_landings_n": sum(1 for tr in trs if tr.landed),
        "logged_takeoff_s": t_to,
        "replay_takeoff_s": r_to,
        "takeoff_diff_s": r_to - t_to,
        "logged_landing_s": t_ld,
        "replay_landing_s": r_ld,
        "landing_diff_s": r_ld - t_ld,
        "false_landed_count": int(metrics.false_landed_count[last]),
        "false_landed_total_s": float(metrics.false_landed_total_s[last]),
        "false_landed_longest_s": float(metrics.false_landed_longest_s[last]),
        "false_disarm": bool(metrics.false_disarm[last]),
        "logged_disarm_s": lg_d,
        "logged_disarm_how": disarms[0][1] if disarms else "",
        "replay_disarm_s": rp_d,
        "disarm_diff_s": rp_d - lg_d,
        "transitions_logged_n": view["counts"]["logged"],
        "transitions_reproduced_n": view["counts"]["reproduced"],
        "transitions_extra_n": view["counts"]["extra"],
        "agrees": bool(res.agrees),
    }
