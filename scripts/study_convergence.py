"""Physics-rate convergence study (issue 14): the same draws at several JSBSim rates against a
1200 Hz reference, run by run (:mod:`fwland.study.convergence`).

Flies ``--runs`` draws of every scenario of every airframe (seed 0, the default study's draws)
at each configuration (physics rate / trace rate, Hz): the study rates at the sweep's 200 Hz
trace, plus the reference flown with another JSBSim seed (the difference a new realisation of
JSBSim's per-step turbulence makes: the yardstick for the turbulent flights). Each flight is
evaluated on the default grid on both airspeed paths; the delays and events are compared at
the PX4 default and at the point the sweep's rule recommends from the reference flights, per
airframe and path.

Writes ``<out>/convergence.csv`` (one row per configuration: every figure of
:func:`fwland.study.convergence.compare` and what it fails), ``<out>/convergence_runs.csv``
(one row per configuration and run: the facts, the delays and events at both points) and
``<out>/convergence.png``, and prints the table and the chosen rate: the lowest study rate
that passes every tolerance, with every finer rate passing too.

    python scripts/study_convergence.py [--runs 8] [--jobs 2] [-o docs/convergence]
    python scripts/study_convergence.py --replot docs/convergence   (the figure from its CSV)
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from fwland.io.csvformat import fmt_metric
from fwland.io.plotting import pyplot
from fwland.sim.simulator import DEFAULT_PHYSICS, PhysicsRates
from fwland.study.convergence import (
    DEFAULT_TOLERANCES,
    DELAYS,
    EVENTS,
    FACTS,
    REFERENCE_PHYSICS_HZ,
    STUDY_PHASE_RATES,
    STUDY_RATES_HZ,
    STUDY_TRACE_HZ,
    compare,
    distribution_figures,
    fly_at,
    passes,
    recommended_index,
    worse_than_yardstick,
)
from fwland.study.plan import SimTask, SweepConfig, SweepPlan, plan_sweep

TRACE_HZ = STUDY_TRACE_HZ
#: A configuration: (physics: one rate ``"600"`` or per phase ``"600/200/400"``, contact / air /
#: rest, fwland.sim.simulator.PhysicsRates; trace Hz; JSBSim reseeded).
Config = tuple[str, float, bool]
REFERENCE: Config = (f"{REFERENCE_PHYSICS_HZ:g}", TRACE_HZ, False)
#: The yardstick: the reference with another JSBSim seed (another turbulence realisation).
YARDSTICK: Config = (f"{REFERENCE_PHYSICS_HZ:g}", TRACE_HZ, True)
#: Flown besides the study rates: the yardstick.
EXTRA_CONFIGS: tuple[Config, ...] = (YARDSTICK,)
SUBSETS = ("deterministic", "turbulent")


def rates_of(physics: str) -> PhysicsRates:
    """``"600"`` or ``"600/200/400"`` as :class:`PhysicsRates`."""
    hz = [float(x) for x in physics.split("/")]
    return PhysicsRates.fixed(hz[0]) if len(hz) == 1 else PhysicsRates(*hz)


def is_fixed(physics: str) -> bool:
    return "/" not in physics


def _fly(args: tuple[SimTask, Config]) -> dict[str, Any]:
    task, (physics, rate_hz, reseed) = args
    return fly_at(task, rates_of(physics), rate_hz, reseed=reseed)


def label(cfg: Config) -> str:
    return f"{cfg[0]} @ {cfg[1]:g}" + (" reseeded" if cfg[2] else "")


def run_study(
    plan: SweepPlan, configs: Sequence[Config], jobs: int
) -> dict[Config, list[dict[str, Any]]]:
    """Every task of ``plan`` at every configuration (results in task order)."""
    tasks = list(plan.tasks())
    work = [(t, cfg) for cfg in configs for t in tasks]
    with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as ex:
        flat = list(ex.map(_fly, work, chunksize=4))
    n = len(tasks)
    return {cfg: flat[i * n : (i + 1) * n] for i, cfg in enumerate(configs)}


def point_indices(
    plan: SweepPlan, ref: Sequence[Mapping[str, Any]]
) -> tuple[dict[str, list[dict[str, int]]], dict[str, dict[str, int]]]:
    """Per run and path the default and the recommended point (recommended by the sweep's rule
    from the reference flights of the run's airframe, per airspeed path)."""
    tasks = list(plan.tasks())
    rec: dict[str, dict[str, int]] = {}
    for af in plan.airframes:
        runs = [
            (t.run.scenario, r) for t, r in zip(tasks, ref, strict=True) if t.run.airframe == af
        ]
        rec[af] = {p: recommended_index(plan, af, p, runs) for p in plan.airspeed_paths}
    default = [dict.fromkeys(plan.airspeed_paths, plan.default_index) for _ in tasks]
    recommended = [rec[t.run.airframe] for t in tasks]
    return {"default": default, "recommended": recommended}, rec


def write_runs_csv(
    path: Path,
    plan: SweepPlan,
    results: Mapping[Config, Sequence[Mapping[str, Any]]],
    points: Mapping[str, Sequence[Mapping[str, int]]],
) -> None:
    tasks = list(plan.tasks())
    cols = ["physics_hz", "trace_hz", "reseeded", "airframe", "scenario", "draw_index", "status"]
    cols += list(FACTS)
    for p in plan.airspeed_paths:
        for lbl in points:
            cols += [f"{p}_{lbl}_{m}" for m in (*DELAYS, *EVENTS)]
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for cfg, runs in results.items():
            for i, (t, r) in enumerate(zip(tasks, runs, strict=True)):
                row = [cfg[0], f"{cfg[1]:g}", str(int(cfg[2])), t.run.airframe]
                row += [t.run.scenario]
                row += [str(t.run.draw_index), r["status"].split(":")[0]]
                row += [fmt_metric(r["facts"].get(k, math.nan)) for k in FACTS]
                for p in plan.airspeed_paths:
                    for index in points.values():
                        m = r["metrics"].get(p)
                        for name in (*DELAYS, *EVENTS):
                            v = math.nan if m is None else float(getattr(m, name)[index[i][p]])
                            row.append(fmt_metric(v))
                w.writerow(row)


def plot(path: Path, table: Sequence[Mapping[str, Any]]) -> None:
    """Left: the share of deterministic runs within tolerance of 1200 Hz per rate; right: the
    p95 delay differences of both subsets, with the yardstick (another JSBSim seed)."""
    tol = DEFAULT_TOLERANCES
    plt = pyplot("the convergence figure")
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))

    def rows(subset: str, fixed: bool = True) -> list[Mapping[str, Any]]:
        return [
            r
            for r in table
            if r["subset"] == subset
            and r["trace_hz"] == TRACE_HZ
            and not r["reseeded"]
            and is_fixed(r["physics_hz"]) == fixed
        ]

    det = rows("deterministic")
    x = [float(r["physics_hz"]) for r in det]
    ax = axes[0]
    for name, _a, _r in tol.facts:
        line = ax.plot(x, [100 * r[f"{name}_within"] for r in det], "o-", label=name)[0]
        for r in rows("deterministic", fixed=False):  # per phase: at its contact rate
            ax.plot(
                [rates_of(r["physics_hz"]).contact_hz],
                [100 * r[f"{name}_within"]],
                "*" if r["physics_hz"] == DEFAULT_PHYSICS.label() else "x",
                color=line.get_color(),
                ms=9,
            )
    for lbl in ("default", "recommended"):
        ax.plot(x, [100 * r[f"events_same_{lbl}"] for r in det], "s--", label=f"events, {lbl}")
    ax.plot([], [], "k*", ms=9, label=f"per phase {DEFAULT_PHYSICS.label()} (contact/air/rest)")
    ax.plot([], [], "kx", ms=9, label="per phase, air rate only")
    ax.axhline(100 * tol.share, color="k", ls="--", lw=0.8, label=f"{100 * tol.share:g} % (facts)")
    ax.axhline(100 * tol.events_share, color="r", ls=":", lw=0.8, label="99 % (events)")
    ax.set_xscale("log")
    ax.set_xlabel(f"JSBSim rate (Hz), trace {TRACE_HZ:g} Hz")
    ax.set_ylabel("runs within tolerance of 1200 Hz (%)")
    ax.set_title("without JSBSim turbulence (deterministic)", fontsize=9)
    ax.legend(fontsize=6, loc="lower left")
    ax.grid(alpha=0.3)
    ax = axes[1]
    for subset, style in (("deterministic", "o-"), ("turbulent", "^:")):
        sub = rows(subset)
        for d in DELAYS:
            key = f"{d}_p95_diff_recommended"
            line = ax.plot(
                [float(r["physics_hz"]) for r in sub],
                [r[key] for r in sub],
                style,
                label=f"{d}, {subset}",
            )[0]
            for r in rows(subset, fixed=False):
                ax.plot(
                    [rates_of(r["physics_hz"]).contact_hz],
                    [r[key]],
                    "*" if r["physics_hz"] == DEFAULT_PHYSICS.label() else "x",
                    color=line.get_color(),
                    ms=9,
                )
    for r in table:
        if r["reseeded"] and r["subset"] == "turbulent":
            ax.axhline(
                r["landing_delay_s_p95_diff_recommended"],
                color="grey",
                ls="-.",
                lw=0.8,
                label="landing delay, turbulent: another JSBSim seed",
            )
    ax.axhline(tol.delay_p95_s, color="k", ls="--", lw=0.8, label="tolerance (p95)")
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=1e-2)
    ax.set_xlabel(f"JSBSim rate (Hz), trace {TRACE_HZ:g} Hz")
    ax.set_ylabel("p95 |delay difference| to 1200 Hz, recommended setting (s)")
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


TABLE_COLUMNS = (
    "t_touchdown_s_within",
    "t_touchdown_s_p95_diff",
    "slide_distance_m_within",
    "release_airspeed_m_s_within",
    "release_groundspeed_m_s_within",
    "touchdown_sink_m_s_within",
    "liftoff_s_within",
    "rocking_p95_rad_s_within",
    "parked_f_z_sd_m_s2_within",
    "bounces_same",
    "landing_delay_s_median_diff_default",
    "landing_delay_s_p95_diff_default",
    "takeoff_delay_s_p95_diff_default",
    "landing_delay_s_p95_diff_recommended",
    "takeoff_delay_s_p95_diff_recommended",
    "events_same_default",
    "events_same_recommended",
)


def write_table(path: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    keys = list(rows[0])
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(keys)
        for r in rows:
            w.writerow([r[k] if isinstance(r[k], str) else fmt_metric(float(r[k])) for k in keys])


DIST_COLUMNS = (
    "landing_delay_s_median_recommended",
    "landing_delay_s_p95_recommended",
    "takeoff_delay_s_median_recommended",
    "takeoff_delay_s_p95_recommended",
    "events_default",
    "events_recommended",
)


def print_distributions(dist: Sequence[Mapping[str, Any]]) -> None:
    """All runs as samples: the smallest KS p-value over the facts, the aggregate delays and
    the event totals (each with the reference's value)."""
    print(f"all runs as samples (value / {label(REFERENCE)} reference):")
    print(f"{'config':<18}{'min KS p':>9}  " + "  ".join(f"{c[:22]:>22}" for c in DIST_COLUMNS))
    for r in dist:
        ks = min(
            (v for k, v in r.items() if k.endswith("_ks_p") and math.isfinite(v)), default=math.nan
        )
        cells = "  ".join(f"{r[c]:>10.3f} / {r[c + '_ref']:<9.3f}" for c in DIST_COLUMNS)
        print(f"{label((r['physics_hz'], r['trace_hz'], r['reseeded'])):<18}{ks:>9.3f}  {cells}")


def verdicts(table: Sequence[Mapping[str, Any]], subset: str | None = None) -> dict[str, bool]:
    """Per physics configuration (not reseeded): whether it fails (on ``subset``, or either)."""
    fails: dict[str, bool] = {}
    for r in table:
        if r["trace_hz"] == TRACE_HZ and not r["reseeded"] and subset in (None, r["subset"]):
            fails[r["physics_hz"]] = fails.get(r["physics_hz"], False) or bool(r["fails"])
    return fails


def choose(table: Sequence[Mapping[str, Any]]) -> float:
    """The lowest study rate that passes on both subsets, every finer study rate passing too."""
    fails = {float(k): v for k, v in verdicts(table).items() if is_fixed(k)}
    chosen = REFERENCE_PHYSICS_HZ
    for rate in sorted(fails, reverse=True):
        if fails[rate]:
            break
        chosen = rate
    return chosen


def replot(out: Path) -> None:
    """Redraw ``out/convergence.png`` from ``out/convergence.csv``."""
    with open(out / "convergence.csv", newline="") as f:
        rows: list[dict[str, Any]] = []
        for r in csv.DictReader(f):
            row: dict[str, Any] = {}
            for k, v in r.items():
                if k in ("subset", "fails", "physics_hz"):
                    row[k] = v
                elif k == "reseeded":
                    row[k] = v not in ("0", "0.0000", "False")
                else:
                    row[k] = float(v)
            rows.append(row)
    plot(out / "convergence.png", rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=8, help="draws per airframe and scenario")
    ap.add_argument("--replot", metavar="DIR", help="only redraw DIR/convergence.png")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--airframe", action="append", default=[])
    ap.add_argument("-o", "--out", default="docs/convergence")
    args = ap.parse_args()
    if args.replot:
        replot(Path(args.replot))
        return 0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_sweep(
            SweepConfig(airframes=tuple(args.airframe), runs=args.runs, output_dir=tmp)
        )
    configs: list[Config] = [(f"{r:g}", TRACE_HZ, False) for r in STUDY_RATES_HZ]
    configs += [(r.label(), TRACE_HZ, False) for r in STUDY_PHASE_RATES]
    configs += EXTRA_CONFIGS
    t0 = time.perf_counter()
    results = run_study(plan, configs, args.jobs)
    wall = time.perf_counter() - t0
    ref = results[REFERENCE]
    points, rec = point_indices(plan, ref)
    subsets = {
        "deterministic": [
            i for i, r in enumerate(ref) if r["facts"].get("jsbsim_turbulence") == 0.0
        ],
        "turbulent": [i for i, r in enumerate(ref) if r["facts"].get("jsbsim_turbulence") == 1.0],
    }
    yard = compare(ref, results[YARDSTICK], points, subsets["turbulent"])
    table = []
    for cfg in configs:
        if cfg == REFERENCE:
            continue
        for subset, index in subsets.items():
            figures = compare(ref, results[cfg], points, index)
            if subset == "deterministic":
                fails = passes(figures)
            elif cfg == YARDSTICK:
                fails = []
            else:
                fails = worse_than_yardstick(figures, yard)
            table.append(
                {
                    "physics_hz": cfg[0],
                    "trace_hz": cfg[1],
                    "reseeded": cfg[2],
                    "subset": subset,
                    **figures,
                    "fails": "; ".join(fails),
                }
            )
    dist = []
    for cfg in configs:
        if cfg != REFERENCE:
            figures = distribution_figures(ref, results[cfg], points)
            dist.append({"physics_hz": cfg[0], "trace_hz": cfg[1], "reseeded": cfg[2], **figures})
    write_table(out / "convergence_distributions.csv", dist)
    keys = list(table[0])
    with open(out / "convergence.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(keys)
        for r in table:
            w.writerow([r[k] if isinstance(r[k], str) else fmt_metric(float(r[k])) for k in keys])
    write_runs_csv(out / "convergence_runs.csv", plan, results, points)
    plot(out / "convergence.png", table)
    print(f"runs per configuration: {len(ref)}; wall time {wall:.0f} s with {args.jobs} jobs")
    for af, by_path in rec.items():
        for p, i in by_path.items():
            vals = dict(zip(plan.grid_names, plan.point_values[i], strict=True))
            print(f"recommended from the 1200 Hz runs, {af}/{p}: {vals}")
    head = f"{'config':<18}{'subset':<14}{'runs':>5} " + " ".join(
        f"{c[:12]:>12}" for c in TABLE_COLUMNS
    )
    print(head)
    for r in table:
        cells = " ".join(f"{float(r[c]):12.4f}" for c in TABLE_COLUMNS)
        cfg = label((r["physics_hz"], r["trace_hz"], r["reseeded"]))
        print(f"{cfg:<18}{r['subset']:<14}{int(r['runs']):>5} {cells}  {r['fails'] or 'PASS'}")
    print_distributions(dist)
    print(f"chosen_physics_hz: {choose(table):g}")
    det = verdicts(table, "deterministic")
    for r in STUDY_PHASE_RATES:
        verdict = "fails" if det[r.label()] else "passes"
        print(f"per phase {r.label()} (contact/air/rest): {verdict} on the deterministic runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
