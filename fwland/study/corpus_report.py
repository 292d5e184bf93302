"""The files of a corpus run (``fwland logs``, docs/replay.md "Many logs at once"), in the sweep's
column vocabulary and number formats (:mod:`fwland.study.report_tables`,
:mod:`fwland.io.csvformat`), one table set per detector (prefix ``fixed_wing`` or
``multicopter``; only detectors with a replayed log):

- ``<prefix>_logs.csv``: one row per log, the replay at the log's own parameters: vehicle,
  profile, what stood in, logged vs reconstructed first takeoff and first landing and their
  differences, false landings in flight, logged and reconstructed disarm;
- ``<prefix>_runs.csv``: one row per log and point (the sweep's ``_runs.csv``): the per-run
  metrics of :mod:`fwland.study.corpus_metrics`;
- ``<prefix>.csv``: one row per point (the sweep's ``<airframe>.csv``): run counts, rates with
  95 % Wilson intervals, delay median / p95 / max (:class:`fwland.study.aggregate.Aggregator`);
- with a grid, the recommendation (:func:`fwland.study.recommend.recommend`), its
  ``<prefix>_recommended.params`` when the logs share one profile, and with two swept
  parameters the heat maps ``<prefix>_<metric>.png`` (:mod:`fwland.study.report_figures`);

and ``skipped.csv`` (each log that was not replayed, with the reason) and ``logs.json`` (versions,
options, every input with its SHA-256 and status, the recommendations, the files). Rows are in
log-name order; nothing holds a time or an absolute path, so the same logs and options give the
same bytes (``--jobs`` and ``--executor`` are not recorded: they do not change a result).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from fwland import __version__
from fwland.core.params import canonical_name
from fwland.io.atomic import atomic_open, atomic_write_text
from fwland.io.csvformat import fmt_int, fmt_metric, fmt_value, replay_cell
from fwland.io.jsonsafe import json_safe
from fwland.io.paramsfile import write_params_file
from fwland.io.plotting import have_matplotlib
from fwland.metrics.definitions import POINT_METRICS, RUN_FLAGS
from fwland.study.aggregate import Aggregator, aggregate_columns
from fwland.study.recommend import Recommendation, recommend
from fwland.study.report_figures import HEATMAPS, write_heatmap
from fwland.study.report_tables import INTEGER_METRICS, CsvTable

#: File prefix per detector.
PREFIX = {"fixed-wing": "fixed_wing", "multicopter": "multicopter"}
#: Columns of ``<prefix>_logs.csv`` (the worker's row keys, in order).
LOG_COLUMNS = (
    "log", "detector", "vehicle", "vehicle_evidence", "px4_version", "profile", "rate_hz",
    "reference", "substitutions_n", "substitutions", "logged_takeoffs_n", "logged_landings_n",
    "logged_takeoff_s", "replay_takeoff_s", "takeoff_diff_s", "logged_landing_s",
    "replay_landing_s", "landing_diff_s", "false_landed_count", "false_landed_total_s",
    "false_landed_longest_s", "false_disarm", "logged_disarm_s", "logged_disarm_how",
    "replay_disarm_s", "disarm_diff_s", "transitions_logged_n", "transitions_reproduced_n",
    "transitions_extra_n", "agrees",
)  # fmt: skip
#: Leading columns of ``<prefix>_runs.csv`` and ``<prefix>.csv``.
RUN_KEYS = ("log", "profile", "point", "point_index")
AGG_KEYS = ("detector", "point", "point_index")
SKIPPED_COLUMNS = ("log", "status", "reason")
#: The reference of every corpus metric, stated in logs.json.
TRUTH_RULE = (
    "each log is one run; PX4's logged landed state is the truth: before the first logged "
    "takeoff the vehicle counts as held (release = the logged takeoff, throw = tolerance before "
    "it), airborne while the log says flying except the tolerance before a logged landing, "
    "touchdown = the first logged landing after the takeoff minus the tolerance; landing and "
    "disarm delays are given against the logged landing, takeoff delays against the logged "
    "takeoff"
)

#: Heat-map titles for logs (the sweep's name a scenario; a log's delays are against the log).
LOG_TITLES = {
    "landing_delay_p95_s": "p95 landing delay after the logged landing",
    "false_landed_rate": "false-landed rate (logs)",
    "takeoff_delay_p95_s": "p95 takeoff delay after the logged takeoff",
}
#: How the recommendation rule's sweep words read for logs.
RULE_FOR_LOGS = (
    "for logs: the runs of the airframe are the logs of this detector; the approach runs the "
    "logs with a logged landing; 'in hand' is on the ground before the logged takeoff"
)


def _cell(value: Any, name: str) -> str:
    if isinstance(value, bool | np.bool_):
        return fmt_value(bool(value))
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return replay_cell(name, float(value))
    return str(value)


def _uniform(values: Sequence[Sequence[float]]) -> tuple[float, ...] | None:
    """The values when every log has the same ones, else None."""
    first = tuple(values[0]) if values else None
    return first if all(tuple(v) == first for v in values) else None


def write_corpus_reports(
    plan: Any, records: Sequence[Mapping[str, Any]]
) -> tuple[list[Path], list[dict[str, Any]]]:
    """Write every file (module docstring) from ``records`` (one per log, in name order);
    returns the paths written and one summary per detector table."""
    out = plan.output_dir
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    summaries: list[dict[str, Any]] = []
    for detector, prefix in PREFIX.items():
        recs = [r for r in records if r["status"] == "ok" and r["detector"] == detector]
        if recs:
            f, s = _write_table(plan, detector, prefix, recs)
            files += f
            summaries.append(s)
    skipped = out / "skipped.csv"
    with atomic_open(skipped) as fh:
        table = CsvTable(fh, SKIPPED_COLUMNS)
        for r in records:
            if r["status"] != "ok":
                table.row({"log": r["name"], "status": r["status"], "reason": r["reason"]})
    files.append(skipped)
    sidecar = out / "logs.json"
    files.append(sidecar)
    doc = _sidecar(plan, records, summaries, files)
    atomic_write_text(sidecar, json.dumps(json_safe(doc), indent=2) + "\n")
    return files, summaries


def _write_table(
    plan: Any, detector: str, prefix: str, recs: Sequence[Mapping[str, Any]]
) -> tuple[list[Path], dict[str, Any]]:
    out: Path = plan.output_dir
    names = list(recs[0]["grid"])
    kinds: tuple[str, ...] = tuple(recs[0]["point_kinds"])
    n_points = len(kinds)
    n_grid = sum(1 for k in kinds if k == "grid")
    files = [out / f"{prefix}_logs.csv", out / f"{prefix}_runs.csv", out / f"{prefix}.csv"]
    with atomic_open(files[0]) as fh:
        table = CsvTable(fh, LOG_COLUMNS)
        for r in recs:
            table.row({c: _cell(r["row"][c], c) for c in LOG_COLUMNS})
    agg = Aggregator(n_points)
    with atomic_open(files[1]) as fh:
        table = CsvTable(fh, (*RUN_KEYS, *names, *RUN_FLAGS, *POINT_METRICS))
        for r in recs:
            m = r["metrics"]
            agg.add(m)
            flags = {f: fmt_value(bool(getattr(m, f))) for f in RUN_FLAGS}
            for i, kind in enumerate(kinds):
                cells = {"log": r["name"], "profile": r["profile"], "point": kind,
                         "point_index": str(i), **flags}  # fmt: skip
                cells.update({n: fmt_value(v) for n, v in zip(names, r["point_values"][i],
                                                              strict=True)})  # fmt: skip
                for metric in POINT_METRICS:
                    v = np.asarray(getattr(m, metric))[i]
                    cells[metric] = (fmt_int if metric in INTEGER_METRICS else fmt_metric)(v)
                table.row(cells)
    tab = agg.table()
    shown = [_uniform([r["point_values"][i] for r in recs]) for i in range(n_points)]
    with atomic_open(files[2]) as fh:
        table = CsvTable(fh, (*AGG_KEYS, *names, *aggregate_columns()))
        for i, kind in enumerate(kinds):
            vals = shown[i]
            cells = {"detector": detector, "point": kind, "point_index": str(i)}
            cells.update(
                {n: (fmt_value(vals[j]) if vals is not None else "") for j, n in enumerate(names)}
            )
            for col in aggregate_columns():
                v = tab[col][i]
                cells[col] = fmt_int(v) if col.endswith("_n") else fmt_metric(v)
            table.row(cells)
    profiles = sorted({r["profile"] for r in recs})
    summary: dict[str, Any] = {
        "detector": detector,
        "logs_n": len(recs),
        "profiles": profiles,
        "grid": {n: list(recs[0]["grid"][n]) for n in names},
        "points": {
            kind: _point(tab, i, names, shown[i]) for i, kind in enumerate(kinds) if kind != "grid"
        },
    }
    if n_grid:
        default_vals = shown[n_grid]  # the "default" point (nan-free when uniform)
        rec = recommend(
            {k: np.asarray(v)[:n_grid] for k, v in tab.items()},
            np.asarray([shown[i] for i in range(n_grid)], dtype=np.float64),
            default_vals,
        )
        summary.update(_recommendation(tab, rec, names, shown))
        files += _heatmaps(
            plan, prefix, detector, names, tab, n_grid, default_vals, shown[rec.index]
        )
        if len(profiles) == 1:
            params = out / f"{prefix}_recommended.params"
            prof = profiles[0]
            values = {
                canonical_name(k, prof): float(v) for k, v in plan.overrides[detector].items()
            }
            best = shown[rec.index] or ()
            values.update(
                {canonical_name(n, prof): float(v) for n, v in zip(names, best, strict=True)}
            )
            write_params_file(params, values, profile=profiles[0])
            files.append(params)
        else:
            summary["notes"] = [
                f"no {prefix}_recommended.params: the logs use {len(profiles)} profiles "
                f"({', '.join(profiles)}), whose parameter files differ"
            ]
    return files, summary


def _point(
    tab: Mapping[str, Any], i: int, names: Sequence[str], values: Sequence[float] | None
) -> dict[str, Any]:
    """The numbers of one point that the printed summary and logs.json show."""
    cols = (
        "runs_n", "landing_runs_n", "launch_runs_n", "landing_delay_median_s",
        "landing_delay_p95_s", "missed_landing_n", "missed_landing_rate", "false_landed_n",
        "false_landed_rate", "false_landed_rate_lo", "false_landed_rate_hi", "false_disarm_n",
        "false_disarm_rate_hi", "takeoff_delay_median_s", "takeoff_delay_p95_s",
        "premature_takeoff_n", "disarm_in_hand_n", "disarm_delay_median_s",
    )  # fmt: skip
    out: dict[str, Any] = {
        "point_index": i,
        "values": dict(zip(names, values, strict=True)) if values is not None else "per log",
    }
    out.update({c: float(np.asarray(tab[c])[i]) for c in cols})
    return out


def _recommendation(
    tab: Mapping[str, Any],
    rec: Recommendation,
    names: Sequence[str],
    shown: Sequence[tuple[float, ...] | None],
) -> dict[str, Any]:
    return {
        "rule": rec.rule,
        "rule_for_logs": RULE_FOR_LOGS,
        "qualified": rec.qualified,
        "n_qualified": rec.n_qualified,
        "recommended": _point(tab, rec.index, names, shown[rec.index]),
    }


def _heatmaps(
    plan: Any,
    prefix: str,
    detector: str,
    names: Sequence[str],
    tab: Mapping[str, Any],
    n_grid: int,
    default_xy: Sequence[float] | None,
    recommended_xy: Sequence[float] | None,
) -> list[Path]:
    """The sweep's HEATMAPS over the two swept parameters (all from the one table: a log has no
    scenario)."""
    if len(names) != 2 or not plan.config.plot or not have_matplotlib():
        return []
    axes = [list(plan.grids[detector][n]) for n in names]
    out = []
    for col, _source, title, label in HEATMAPS:
        z = np.asarray(tab[col], dtype=float)[:n_grid]
        if not np.isfinite(z).any():
            continue  # e.g. no log with a landing
        z = np.where(np.isinf(z), np.nan, z)
        n_logs = int(np.asarray(tab["runs_n"])[0])
        head = f"{detector}, {n_logs} logs: {LOG_TITLES.get(col, title)}"
        if col.endswith("_s"):
            head += "\nblank = missed detections (infinite)"
        path = plan.output_dir / f"{prefix}_{col}.png"
        write_heatmap(path, head, label, names, axes, z, default_xy, recommended_xy)
        out.append(path)
    return out


def _versions() -> dict[str, str]:
    out = {"fwland": __version__, "numpy": np.__version__}
    for dist in ("pyulog",):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def _sidecar(
    plan: Any,
    records: Sequence[Mapping[str, Any]],
    summaries: Iterable[Mapping[str, Any]],
    files: Sequence[Path],
) -> dict[str, Any]:
    c = plan.config
    return {
        "command": "fwland logs",
        "versions": _versions(),
        "options": {
            "vehicle": c.vehicle,
            "profiles": dict(plan.profiles),
            "grid": {d: {n: list(v) for n, v in g.items()} for d, g in plan.grids.items()},
            "set": {d: dict(v) for d, v in plan.overrides.items()},
            "tolerance_s": c.tolerance_s,
            "allow_truncated": c.allow_truncated,
        },
        "truth": TRUTH_RULE,
        "inputs": [
            {
                "log": r["name"],
                "sha256": r.get("sha256", ""),
                "bytes": r.get("bytes", 0),
                "status": r["status"],
                "detector": r.get("detector", ""),
                "profile": r.get("profile", ""),
                "reason": r.get("reason", ""),
                "substitutions": r.get("substitutions", []),
                "notes": r.get("notes", []),
            }
            for r in records
        ],
        "skipped_n": sum(1 for r in records if r["status"] != "ok"),
        "tables": list(summaries),
        "files": [p.name for p in files],
    }


def summary_lines(
    records: Sequence[Mapping[str, Any]], summaries: Sequence[Mapping[str, Any]]
) -> list[str]:
    """The printed end of a corpus run: per log one line, the skipped ones with their reason,
    and per detector the recommended setting against the logs' own and the PX4 default."""
    lines = [
        f"{'log':<40}{'vehicle':<13}{'profile':<13}{'takeoff log/replay s':>22}"
        f"{'landing log/replay s':>22}{'false':>6}{'disarm log/replay s':>21}  subst"
    ]
    for r in records:
        if r["status"] != "ok":
            continue
        w = r["row"]
        lines.append(
            f"{r['name'][:39]:<40}{w['vehicle'][:12]:<13}{w['profile']:<13}"
            f"{_pair(w, 'logged_takeoff_s', 'replay_takeoff_s'):>22}"
            f"{_pair(w, 'logged_landing_s', 'replay_landing_s'):>22}{w['false_landed_count']:>6}"
            f"{_pair(w, 'logged_disarm_s', 'replay_disarm_s'):>21}  {w['substitutions_n']}"
        )
    lines += [f"skipped:  {r['name']}: {r['reason']}" for r in records if r["status"] != "ok"]
    for s in summaries:
        pts = dict(s["points"])
        if "recommended" in s:
            pts = {"recommended": s["recommended"], **pts}
        for label, p in pts.items():
            vals = p["values"]
            shown = " ".join(f"{k}={fmt_value(v)}" for k, v in vals.items()) if isinstance(
                vals, dict) else vals  # fmt: skip
            lines.append(
                f"{s['detector']:<12}{label:<12}{shown:<40} logs {int(p['runs_n'])}: "
                f"p95 landing delay {_short(p['landing_delay_p95_s'], 2)} s, "
                f"missed {int(p['missed_landing_n'])}, false landed {int(p['false_landed_n'])} "
                f"(rate <= {_short(p['false_landed_rate_hi'], 2)}), "
                f"false disarm {int(p['false_disarm_n'])}, "
                f"premature takeoff {int(p['premature_takeoff_n'])}, "
                f"p95 takeoff delay {_short(p['takeoff_delay_p95_s'], 2)} s"
            )
        if "rule" in s:
            lines.append(f"rule ({s['detector']}): {s['rule']}; {s['rule_for_logs']}")
        lines += [f"note ({s['detector']}): {n}" for n in s.get("notes", [])]
    return lines


def _pair(row: Mapping[str, Any], logged: str, replay: str) -> str:
    return f"{_short(row[logged], 3)}/{_short(row[replay], 3)}"


def _short(x: Any, digits: int) -> str:
    v = float(x)
    if math.isnan(v):
        return "-"
    return "inf" if math.isinf(v) else f"{v:.{digits}f}"
