"""Report writers of the sweep (SPEC 9.3, issue 5): one column schema, byte-stable CSVs.

Per airframe, in the output directory:

- ``<airframe>.csv``: one row per airspeed path x scenario (the airframe's scenarios, then
  ``all``) x parameter point (the grid in grid order, first axis slowest, then the PX4 default
  if it is not on the grid): run counts, rates with 95 % Wilson intervals, delay median / p95 /
  max (columns of :func:`fwland.metrics.per_run.aggregate_columns`).
- ``<airframe>_runs.csv``: one row per run x airspeed path x point, with the per-run metrics
  and the Monte Carlo draw values (``draw_<name>``).
- ``<airframe>.json``: versions, settings, command line, time, recommendation and rule. It is
  the completion marker: written last (see :mod:`fwland.io.atomic`).
- ``<airframe>_<path>_<metric>.png``: heat maps over the two swept parameters.
- ``<airframe>_recommended.params``: the recommended values, loadable in QGroundControl.

Numbers are formatted by column kind (:data:`METRIC_FORMAT` for metrics, :data:`VALUE_FORMAT` for
parameter and draw values, integers for counts and flags, ``nan`` / ``inf`` spelled so), rows
end in ``"\\n"``; the same inputs give the same bytes. Grid columns use the names the user gave
(``LNDFW_VELI_MAX`` stays ``LNDFW_VELI_MAX``). Everything is written atomically.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from fwland.io.atomic import atomic_open, atomic_path, atomic_write_text
from fwland.metrics.per_run import (
    BOOL_METRICS,
    COUNT_METRICS,
    POINT_METRICS,
    RUN_FLAGS,
    Aggregator,
    Recommendation,
    aggregate_columns,
    recommend,
)

METRIC_FORMAT = "{:.4f}"
VALUE_FORMAT = "{:.6g}"

#: Leading columns of ``<airframe>.csv`` (grid names follow, then the aggregate columns).
AGG_KEY_COLUMNS = ("airframe", "airspeed_path", "scenario", "point", "point_index")
#: Leading columns of ``<airframe>_runs.csv``.
RUN_KEY_COLUMNS = ("airframe", "scenario", "draw_index", "airspeed_path", "point", "point_index")
RUN_STATUS_COLUMNS = ("status", "failure_reason", *RUN_FLAGS)
#: Per-run metrics written as integers (counts and flags).
INTEGER_METRICS = BOOL_METRICS | COUNT_METRICS
#: Heat maps: (aggregate column, scenario table it is read from, title, colour-bar label);
#: the landing delay comes from the approach runs (as in the recommendation), if swept.
HEATMAPS: tuple[tuple[str, str, str, str], ...] = (
    ("landing_delay_p95_s", "approach", "p95 landing delay (approach runs)", "s"),
    ("false_landed_rate", "all", "false-landed rate (all runs)", "fraction of runs"),
    ("takeoff_delay_p95_s", "all", "p95 takeoff delay after release", "s"),
)


def fmt_metric(x: Any) -> str:
    """A metric value: fixed 4 decimals, ``nan``, ``inf``, ``-inf``."""
    v = float(x)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    text = METRIC_FORMAT.format(v)
    return text[1:] if text == "-0.0000" else text  # tiny negatives round to 0, unsigned


def fmt_value(x: Any) -> str:
    """A parameter or draw value: bool -> 0/1, str as is, numbers ``%.6g``."""
    if isinstance(x, bool | np.bool_):
        return "1" if x else "0"
    if isinstance(x, str):
        return x
    if x is None:
        return ""
    v = float(x)
    if math.isnan(v):
        return "nan"
    return VALUE_FORMAT.format(v + 0.0)


def fmt_int(x: Any) -> str:
    """A count or flag (floats holding integers allowed); nan -> ``nan``."""
    v = float(x)
    return "nan" if math.isnan(v) else str(round(v))


class CsvTable:
    """A CSV with a fixed header; rows are mappings already formatted as strings."""

    def __init__(self, f: IO[str], columns: Sequence[str]) -> None:
        self.columns = tuple(columns)
        self._w = csv.writer(f, lineterminator="\n")
        self._w.writerow(self.columns)

    def row(self, values: Mapping[str, str]) -> None:
        self._w.writerow([values[c] for c in self.columns])

    def writerow(self, cells: Sequence[str]) -> None:
        """A row already in column order."""
        self._w.writerow(cells)


def aggregate_header(grid_names: Sequence[str]) -> tuple[str, ...]:
    """Columns of ``<airframe>.csv``."""
    return (*AGG_KEY_COLUMNS, *grid_names, *aggregate_columns())


def runs_header(grid_names: Sequence[str], draw_keys: Sequence[str]) -> tuple[str, ...]:
    """Columns of ``<airframe>_runs.csv``."""
    return (
        *RUN_KEY_COLUMNS,
        *grid_names,
        *RUN_STATUS_COLUMNS,
        *POINT_METRICS,
        *(f"draw_{k}" for k in draw_keys),
    )


def point_cells(
    grid_names: Sequence[str], values: Sequence[float], kind: str, index: int
) -> dict[str, str]:
    """The point-identifying cells shared by both CSVs."""
    cells = {"point": kind, "point_index": str(index)}
    cells.update({n: fmt_value(v) for n, v in zip(grid_names, values, strict=True)})
    return cells


def aggregate_rows(
    airframe: str,
    airspeed_path: str,
    scenario: str,
    table: Mapping[str, Any],
    grid_names: Sequence[str],
    point_values: Sequence[Sequence[float]],
    point_kinds: Sequence[str],
) -> Iterable[dict[str, str]]:
    """Formatted rows of one (path, scenario) block of ``<airframe>.csv``, in point order."""
    for i, (vals, kind) in enumerate(zip(point_values, point_kinds, strict=True)):
        cells = {"airframe": airframe, "airspeed_path": airspeed_path, "scenario": scenario}
        cells.update(point_cells(grid_names, vals, kind, i))
        for col in aggregate_columns():
            v = table[col][i]
            is_count = col.endswith("_n")
            cells[col] = fmt_int(v) if is_count else fmt_metric(v)
        yield cells


def run_metric_cells(metrics: Mapping[str, Sequence[float]], i: int) -> dict[str, str]:
    """Formatted per-run metric cells of point ``i``."""
    return {
        name: (fmt_int if name in INTEGER_METRICS else fmt_metric)(metrics[name][i])
        for name in POINT_METRICS
    }


def write_json(path: Path, meta: Mapping[str, Any]) -> None:
    """The JSON sidecar (atomic; NaN/inf written as null)."""
    atomic_write_text(path, json.dumps(_json_safe(meta), indent=2, sort_keys=False) + "\n")


def _json_safe(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_recommended_params(
    path: Path, values: Mapping[str, float], base_file: str | None, profile: str
) -> None:
    """``values`` (PX4 names of the profile) as a QGC .params file, via fwland.core.params.

    With ``base_file`` (the user's ``--params``) every line of it is kept, values replaced.
    """
    from fwland.io.paramsfile import read_params_file, write_params_file

    base = read_params_file(base_file, profile) if base_file else None
    with atomic_path(path) as tmp:
        write_params_file(tmp, dict(values), base=base, profile=profile)


def write_heatmap(
    path: Path,
    title: str,
    label: str,
    grid_names: Sequence[str],
    axes: Sequence[Sequence[float]],
    z: Any,
    default_xy: Sequence[float] | None,
    recommended_xy: Sequence[float] | None,
) -> None:
    """One heat map of ``z`` (``(len(axes[0]), len(axes[1]))``) over two swept parameters.

    The first grid parameter is on the y axis, the second on the x axis; the PX4 default is a
    white star, the recommendation a red circle. matplotlib (Agg) is imported here only.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    y, x = np.asarray(axes[0], float), np.asarray(axes[1], float)
    data = np.ma.masked_invalid(np.asarray(z, dtype=float).reshape(len(y), len(x)))
    fig, ax = plt.subplots(figsize=(6.4, 5.0), dpi=100)
    try:
        mesh = ax.pcolormesh(_edges(x), _edges(y), data, cmap="viridis", shading="flat")
        fig.colorbar(mesh, ax=ax, label=label)
        if default_xy is not None:
            ax.plot(
                default_xy[1],
                default_xy[0],
                "*",
                ms=16,
                mfc="white",
                mec="black",
                label="PX4 default",
            )
        if recommended_xy is not None:
            ax.plot(
                recommended_xy[1],
                recommended_xy[0],
                "o",
                ms=11,
                mfc="none",
                mec="red",
                mew=2.5,
                label="recommended",
            )
        ax.set_xlabel(grid_names[1])
        ax.set_ylabel(grid_names[0])
        ax.set_title(title, fontsize=10)
        ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
        fig.tight_layout()
        with atomic_open(path, "wb") as f:
            fig.savefig(f, format="png", metadata={"Software": None})
    finally:
        plt.close(fig)


def _edges(c: Any) -> Any:
    c = np.asarray(c, dtype=float)
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def summary_lines(summaries: Sequence[Mapping[str, Any]]) -> list[str]:
    """The short end-of-sweep table: per airframe and path, recommended vs PX4 default.

    p95 landing delay over the approach runs; rates in % of the runs they apply to: missed
    landing and "flying" while parked (runs with a landing), false landed and false disarm in
    the air (all runs), premature takeoff in the hand (hand launches).
    """
    head = (
        f"{'airframe':<14}{'path':<8}{'setting':<13}{'values':<36}{'p95 land s':>11}"
        f"{'missed':>8}{'fly parked':>11}{'false land':>11}{'false disarm':>13}"
        f"{'premature':>10}"
    )
    lines = [head, "-" * len(head)]
    for s in summaries:
        for key, label in (("recommended", "recommended"), ("px4_default", "PX4 default")):
            r = s[key]
            vals = " ".join(f"{k}={fmt_value(v)}" for k, v in r["values"].items())
            lines.append(
                f"{s['airframe']:<14}{s['airspeed_path']:<8}{label:<13}{vals:<36}"
                f"{_short(r['landing_delay_p95_s']):>11}{_rate(r['missed_landing_rate']):>8}"
                f"{_rate(r.get('false_flying_rate')):>11}{_rate(r['false_landed_rate']):>11}"
                f"{_rate(r['false_disarm_rate']):>13}{_rate(r['premature_takeoff_rate']):>10}"
            )
    return lines


def _short(x: Any) -> str:
    v = float("nan") if x is None else float(x)
    return "nan" if math.isnan(v) else ("inf" if math.isinf(v) else f"{v:.2f}")


def _rate(x: Any) -> str:
    v = float("nan") if x is None else float(x)
    return "-" if math.isnan(v) else f"{100 * v:.1f}%"


# --------------------------------------------------------------------------------------------
# A whole sweep's reports, streamed from the run store
# --------------------------------------------------------------------------------------------


def draw_keys_for(plan: Any, airframe: str) -> tuple[str, ...]:
    """Draw-value names of the airframe's scenarios (first-appearance order)."""
    from fwland.sim.scenarios import draw_scenario

    keys: dict[str, None] = {}
    for sc in plan.scenarios[airframe]:
        keys.update(dict.fromkeys(draw_scenario(airframe, sc, plan.config.seed, 0).values))
    return tuple(keys)


def write_reports(
    plan: Any, records: Iterable[tuple[str, Mapping[str, Any]]]
) -> tuple[list[Path], list[dict[str, Any]], dict[str, int]]:
    """Write every airframe's reports from ``records`` sorted by (airframe, scenario, draw).

    ``plan`` is a :class:`fwland.study.sweep.SweepPlan`. Returns (files, summaries, failure counts).
    """
    files: list[Path] = []
    summaries: list[dict[str, Any]] = []
    failures: dict[str, int] = {}
    grouped = itertools.groupby(records, key=lambda kr: kr[0].split("/")[0])
    for airframe, group in grouped:
        f, s, fails = _write_airframe(plan, airframe, group)
        files += f
        summaries += s
        failures.update({f"{airframe}/{k}": v for k, v in fails.items()})
    return files, summaries, failures


def _write_runs(
    plan: Any, airframe: str, records: Iterable[tuple[str, Mapping[str, Any]]], path: Path
) -> tuple[dict[tuple[str, str], Aggregator], dict[str, int]]:
    """Stream ``<airframe>_runs.csv``; return the aggregators per (path, scenario)."""
    from fwland.study.sweep import record_metrics

    n_points = len(plan.points)
    aggs = {
        (p, sc): Aggregator(n_points)
        for p in plan.airspeed_paths
        for sc in plan.scenarios[airframe]
    }
    draw_keys = draw_keys_for(plan, airframe)
    failures: dict[str, int] = {}
    nan_metrics = {name: [math.nan] * n_points for name in POINT_METRICS}
    point_cells_ = [
        point_cells(plan.grid_names, v, k, i)
        for i, (v, k) in enumerate(zip(plan.point_values, plan.point_kinds, strict=True))
    ]
    with atomic_open(path) as f:
        table = CsvTable(f, runs_header(plan.grid_names, draw_keys))
        for key, rec in records:
            _af, scenario, draw_index = key.split("/")
            ok = rec["status"] == "ok"
            if not ok:
                reason = str(rec["failure_reason"]).split(":")[0]
                failures[reason] = failures.get(reason, 0) + 1
            fixed = {
                "airframe": airframe,
                "scenario": scenario,
                "draw_index": str(int(draw_index)),
                "status": rec["status"],
                "failure_reason": str(rec["failure_reason"]),
                **{f: fmt_value(bool(rec.get("flags", {}).get(f, False))) for f in RUN_FLAGS},
            }
            draw = rec.get("draw", {})
            fixed.update({f"draw_{k}": fmt_value(draw.get(k)) for k in draw_keys})
            for p in plan.airspeed_paths:
                metrics = rec["metrics"][p] if ok else nan_metrics
                if ok:
                    aggs[(p, scenario)].add(record_metrics(rec, p))
                fixed["airspeed_path"] = p
                _write_run_rows(table, fixed, point_cells_, metrics)
    return aggs, failures


def _write_run_rows(
    table: CsvTable,
    fixed: Mapping[str, str],
    point_cells_: Sequence[Mapping[str, str]],
    metrics: Mapping[str, Sequence[float]],
) -> None:
    """The P rows of one run and path: cells formatted column by column (fast path)."""
    formatted = {
        name: [(fmt_int if name in INTEGER_METRICS else fmt_metric)(v) for v in metrics[name]]
        for name in POINT_METRICS
    }
    for i, cells in enumerate(point_cells_):
        table.writerow(
            [
                formatted[c][i] if c in formatted else cells[c] if c in cells else fixed[c]
                for c in table.columns
            ]
        )


def _point_summary(plan: Any, tables: Mapping[str, Mapping[str, Any]], i: int) -> dict[str, Any]:
    table = tables["all"]
    delay = tables.get("approach", table)

    def num(col: str) -> float:
        return float(table[col][i])

    return {
        "point_index": i,
        "values": dict(zip(plan.grid_names, plan.point_values[i], strict=True)),
        "landing_delay_p95_s": float(delay["landing_delay_p95_s"][i]),
        "landing_delay_median_s": float(delay["landing_delay_median_s"][i]),
        "landing_delay_p95_all_touchdowns_s": num("landing_delay_p95_s"),
        "missed_landing_rate": num("missed_landing_rate"),
        "false_landed_rate": num("false_landed_rate"),
        "false_landed_rate_hi": num("false_landed_rate_hi"),
        "false_disarm_rate": num("false_disarm_rate"),
        "false_disarm_rate_hi": num("false_disarm_rate_hi"),
        "false_flying_rate": num("false_flying_rate"),
        "takeoff_delay_p95_s": num("takeoff_delay_p95_s"),
        "premature_takeoff_rate": num("premature_takeoff_rate"),
        "disarm_in_hand_rate": num("disarm_in_hand_rate"),
        "missed_takeoff_rate": num("missed_takeoff_rate"),
        "failed_launch_rate": num("failed_launch_rate"),
        "runs_n": int(num("runs_n")),
    }


def _recommend_path(plan: Any, tables: Mapping[str, Mapping[str, Any]]) -> Recommendation:
    """Recommendation over the grid points: safety over all runs, delay from the approaches."""
    n = plan.n_grid

    def grid_only(t: Mapping[str, Any]) -> dict[str, Any]:
        return {k: np.asarray(v)[:n] for k, v in t.items()}

    delay = tables.get("approach", tables["all"])
    return recommend(
        grid_only(tables["all"]),
        np.asarray(plan.point_values[:n]),
        plan.default_values,
        delay_table=grid_only(delay),
    )


def _write_heatmaps(
    plan: Any,
    airframe: str,
    path_name: str,
    tables: Mapping[str, Mapping[str, Any]],
    rec_index: int,
) -> list[Path]:
    """The HEATMAPS of one airframe and airspeed path (two swept parameters only)."""
    if len(plan.grid_names) != 2 or not _have_matplotlib():
        return []
    n = plan.n_grid
    out = []
    for col, source, title, label in HEATMAPS:
        z = np.asarray(tables.get(source, tables["all"])[col], dtype=float)[:n]
        if not np.isfinite(z).any():
            continue  # e.g. takeoff delay of an airframe without hand launches
        z = np.where(np.isinf(z), np.nan, z)
        head = f"{airframe} ({path_name} airspeed, {plan.config.profile}): {title}"
        if col.endswith("_s"):
            head += "\nblank = missed detections (infinite)"
        target = plan.output_dir / f"{airframe}_{path_name}_{col}.png"
        write_heatmap(
            target,
            head,
            label,
            plan.grid_names,
            plan.grid_axes,
            z,
            plan.default_values,
            plan.point_values[rec_index],
        )
        out.append(target)
    return out


def _have_matplotlib() -> bool:
    """Heat maps need the ``plot`` extra; without it the CSVs are still written."""
    import importlib.util

    return importlib.util.find_spec("matplotlib") is not None


def heatmap_note(plan: Any) -> str:
    """Why heat maps were or were not written (for the JSON sidecar)."""
    if len(plan.grid_names) != 2:
        return f"skipped: heat maps need exactly two swept parameters, got {len(plan.grid_names)}"
    if not _have_matplotlib():
        return 'skipped: matplotlib is not installed (pip install "fwland[plot]")'
    return "written"


def edge_notes(plan: Any, index: int) -> list[str]:
    """A note per swept parameter whose recommended value is at the end of its grid axis."""
    notes = []
    for name, axis, v in zip(
        plan.grid_names, plan.grid_axes, plan.point_values[index], strict=True
    ):
        if len(axis) > 1 and v in (min(axis), max(axis)):
            end = "highest" if v == max(axis) else "lowest"
            notes.append(
                f"the recommended {name}={fmt_value(v)} is the {end} value of the grid: "
                "extend the grid to see whether a value beyond it is better"
            )
    return notes


def _versions() -> dict[str, str]:
    from importlib import metadata

    from fwland import __version__

    out = {"fwland": __version__, "numpy": np.__version__}
    try:
        out["jsbsim"] = metadata.version("jsbsim")
    except metadata.PackageNotFoundError:
        out["jsbsim"] = "not installed"
    return out


def _write_airframe(
    plan: Any, airframe: str, records: Iterable[tuple[str, Mapping[str, Any]]]
) -> tuple[list[Path], list[dict[str, Any]], dict[str, int]]:
    out_dir: Path = plan.output_dir
    runs_path = out_dir / f"{airframe}_runs.csv"
    aggs, failures = _write_runs(plan, airframe, records, runs_path)
    files = [runs_path]
    scenarios = (*plan.scenarios[airframe], "all")
    summaries: list[dict[str, Any]] = []
    recs: dict[str, Recommendation] = {}
    agg_path = out_dir / f"{airframe}.csv"
    with atomic_open(agg_path) as f:
        table = CsvTable(f, aggregate_header(plan.grid_names))
        for p in plan.airspeed_paths:
            parts = [aggs[(p, sc)] for sc in plan.scenarios[airframe]]
            tables = {sc: aggs[(p, sc)].table() for sc in plan.scenarios[airframe]}
            tables["all"] = Aggregator.combined(parts).table()
            for sc in scenarios:
                for row in aggregate_rows(
                    airframe,
                    p,
                    sc,
                    tables[sc],
                    plan.grid_names,
                    plan.point_values,
                    plan.point_kinds,
                ):
                    table.row(row)
            rec = recs[p] = _recommend_path(plan, tables)
            files += _write_heatmaps(plan, airframe, p, tables, rec.index)
            summaries.append(
                {
                    "airframe": airframe,
                    "airspeed_path": p,
                    "rule": rec.rule,
                    "qualified": rec.qualified,
                    "n_qualified": rec.n_qualified,
                    "recommended": _point_summary(plan, tables, rec.index),
                    "px4_default": _point_summary(plan, tables, plan.default_index),
                    "failed_runs": sum(failures.values()),
                    "notes": edge_notes(plan, rec.index),
                }
            )
    files.insert(0, agg_path)
    params_path = out_dir / f"{airframe}_recommended.params"
    write_recommended_params(
        params_path,
        _recommended_values(plan, recs[plan.airspeed_paths[0]].index),
        plan.config.params_file,
        plan.config.profile,
    )
    files.append(params_path)
    json_path = out_dir / f"{airframe}.json"
    write_json(json_path, _sidecar(plan, airframe, summaries, failures, files))
    files.append(json_path)
    return files, summaries, failures


def _recommended_values(plan: Any, index: int) -> dict[str, float]:
    """Recommended swept values plus --set values, under the profile's own PX4 names."""
    from fwland.core.grid import parse_assignments
    from fwland.core.params import canonical_name

    c = plan.config
    vals = {
        canonical_name(k, c.profile): v
        for k, v in parse_assignments(c.set_values, c.profile).items()
    }
    for name, v in zip(plan.grid_names, plan.point_values[index], strict=True):
        vals[canonical_name(name, c.profile)] = float(v)
    return vals


def _sidecar(
    plan: Any,
    airframe: str,
    summaries: Sequence[Mapping[str, Any]],
    failures: Mapping[str, int],
    files: Sequence[Path],
) -> dict[str, Any]:
    import datetime as dt

    c = plan.config
    return {
        "airframe": airframe,
        "versions": _versions(),
        "profile": c.profile,
        "airspeed_paths": list(plan.airspeed_paths),
        "sensor": c.sensor,
        "seed": c.seed,
        "runs_per_scenario": c.runs,
        "scenarios": list(plan.scenarios[airframe]),
        "grid": {n: list(v) for n, v in zip(plan.grid_names, plan.grid_axes, strict=True)},
        "px4_default": dict(zip(plan.grid_names, plan.default_values, strict=True)),
        "base_params": dict(plan.base.values),
        "params_file": c.params_file,
        "command_line": c.command_line,
        "time_utc": dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "failed_runs": dict(failures),
        "heatmaps": heatmap_note(plan),
        "recommendation": list(summaries),
        "recommended_params_from": plan.airspeed_paths[0],
        "files": [p.name for p in files],
    }
