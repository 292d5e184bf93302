"""PX4 main vs v1.18 on the same flights: what the earth-frame F_acc (PR #28216) changes.

Runs the default study (``fwland sweep``'s defaults: every airframe, its scenarios, 40 draws,
the LNDFW_AIRSPD_MAX x LNDFW_VELI_MAX grid) twice through the sweep library
(:func:`fwland.study.sweep.run_sweep`), once under ``px4-1.18`` and once under ``px4-main``.
Draws and every sensor stream are keyed by (seed, airframe, scenario, draw), never by the
profile, so both profiles see the same flights and the same sensor noise; only the detector
differs. Each sweep writes its full report set in ``<out>/<profile>/``.

From those reports this script writes

- ``<out>/px4_main_study.csv``: per airframe, profile and grid point: the hand launches'
  premature-takeoff and disarm-in-hand rates (with Wilson intervals) and takeoff delay, the
  approaches' landing delay (p95, median) and missed-landing rate, and the false-landed rate
  over all runs;
- ``<out>/px4_main_recommendations.csv``: the sweep's recommendation under each profile;
- ``<out>/px4_main_study.png``: per airframe, premature takeoff in the hand versus
  LNDFW_VELI_MAX (alias LNDFW_XYACC_MAX) at LNDFW_AIRSPD_MAX = 6 (PX4's default) and at the
  LNDFW_AIRSPD_MAX px4-1.18 recommends for the airframe, and the approaches' landing delay p95
  at the latter, both profiles on one axis;

and prints one ``name: value`` line per headline number (LNDFW_VELI_MAX 2, 4, 6, 8 at both
LNDFW_AIRSPD_MAX values). The premature-takeoff rate counts hand launches that were not failed
launches (the sweep's ``launch_runs_n``); the landing delay p95 is inf where a landing was
missed in more than 5 % of the approaches.

Re-run it after a change to the simulated world (vibration, throws): it re-flies everything
(``--resume`` continues an interrupted run instead; ``--report-only`` re-reads finished
reports).

    python scripts/study_px4_main.py [-o studies/px4_main] [--runs 40] [--jobs N]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from fwland.io.csvformat import fmt_metric
from fwland.io.plotting import pyplot
from fwland.study.plan import DEFAULT_RUNS, SweepConfig
from fwland.study.sweep import run_sweep

PROFILES = ("px4-1.18", "px4-main")
HEADLINE_VELI = (2.0, 4.0, 6.0, 8.0)
AIRSPD_AT = 6.0  # PX4's LNDFW_AIRSPD_MAX default in both profiles
PATH = "kalman"  # the sweep's default airspeed path
STUDY_COLUMNS = (
    "airframe",
    "profile",
    "LNDFW_AIRSPD_MAX",
    "LNDFW_VELI_MAX",
    "launch_runs_n",
    "premature_takeoff_n",
    "premature_takeoff_rate",
    "premature_takeoff_rate_lo",
    "premature_takeoff_rate_hi",
    "disarm_in_hand_rate",
    "takeoff_delay_p95_s",
    "approach_runs_n",
    "landing_delay_median_s",
    "landing_delay_p95_s",
    "missed_landing_rate",
    "false_landed_rate",
    "false_disarm_rate",
)
REC_COLUMNS = (
    "airframe",
    "profile",
    "qualified",
    "LNDFW_AIRSPD_MAX",
    "LNDFW_VELI_MAX",
    "landing_delay_p95_s",
    "premature_takeoff_rate",
    "false_landed_rate",
    "takeoff_delay_p95_s",
)


def run_sweeps(out: Path, runs: int, jobs: int | None, seed: int, resume: bool) -> None:
    """The default study under each profile, into ``out/<profile>/``."""
    for profile in PROFILES:
        t0 = time.perf_counter()
        cfg = SweepConfig(
            runs=runs,
            profile=profile,
            seed=seed,
            jobs=jobs,
            output_dir=str(out / profile),
            resume=resume,
            command_line=f"scripts/study_px4_main.py --runs {runs} --seed {seed} ({profile})",
        )
        res = run_sweep(cfg)
        print(
            f"# {profile}: {res.n_runs} flights, {res.n_failed} failed, "
            f"{time.perf_counter() - t0:.0f} s",
            file=sys.stderr,
        )


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _num(x: str) -> float:
    return float(x) if x not in ("", "nan") else math.nan


def airframes(out: Path) -> list[str]:
    """Airframes with a finished report under both profiles."""
    have = [{p.stem for p in (out / prof).glob("*.json")} for prof in PROFILES]
    return sorted(set.intersection(*have))


def study_rows(out: Path) -> list[dict[str, str]]:
    """One row per airframe x profile x grid point (see the module docstring)."""
    rows: list[dict[str, str]] = []
    for af in airframes(out):
        for prof in PROFILES:
            agg = [r for r in _rows(out / prof / f"{af}.csv") if r["airspeed_path"] == PATH]
            by: dict[tuple[str, str], dict[str, dict[str, str]]] = {}
            for r in agg:
                if r["point"] != "grid":
                    continue
                key = (r["LNDFW_AIRSPD_MAX"], r["LNDFW_VELI_MAX"])
                by.setdefault(key, {})[r["scenario"]] = r
            for (airspd, veli), sc in by.items():
                hand, appr, every = sc.get("hand_launch", {}), sc.get("approach", {}), sc["all"]
                rows.append(
                    {
                        "airframe": af,
                        "profile": prof,
                        "LNDFW_AIRSPD_MAX": airspd,
                        "LNDFW_VELI_MAX": veli,
                        "launch_runs_n": hand.get("launch_runs_n", "0"),
                        "premature_takeoff_n": hand.get("premature_takeoff_n", "nan"),
                        "premature_takeoff_rate": hand.get("premature_takeoff_rate", "nan"),
                        "premature_takeoff_rate_lo": hand.get("premature_takeoff_rate_lo", "nan"),
                        "premature_takeoff_rate_hi": hand.get("premature_takeoff_rate_hi", "nan"),
                        "disarm_in_hand_rate": hand.get("disarm_in_hand_rate", "nan"),
                        "takeoff_delay_p95_s": hand.get("takeoff_delay_p95_s", "nan"),
                        "approach_runs_n": appr.get("runs_n", "0"),
                        "landing_delay_median_s": appr.get("landing_delay_median_s", "nan"),
                        "landing_delay_p95_s": appr.get("landing_delay_p95_s", "nan"),
                        "missed_landing_rate": appr.get("missed_landing_rate", "nan"),
                        "false_landed_rate": every["false_landed_rate"],
                        "false_disarm_rate": every["false_disarm_rate"],
                    }
                )
    return rows


def recommendation_rows(out: Path) -> list[dict[str, str]]:
    """The sweep's recommendation (airspeed path ``kalman``) per airframe and profile."""
    rows = []
    for af in airframes(out):
        for prof in PROFILES:
            doc = json.loads((out / prof / f"{af}.json").read_text())
            rec = next(s for s in doc["recommendation"] if s["airspeed_path"] == PATH)
            r = rec["recommended"]
            vals = r["values"]
            rows.append(
                {
                    "airframe": af,
                    "profile": prof,
                    "qualified": "1" if rec["qualified"] else "0",
                    "LNDFW_AIRSPD_MAX": f"{vals['LNDFW_AIRSPD_MAX']:g}",
                    "LNDFW_VELI_MAX": f"{vals['LNDFW_VELI_MAX']:g}",
                    "landing_delay_p95_s": fmt_metric(_none_nan(r["landing_delay_p95_s"])),
                    "premature_takeoff_rate": fmt_metric(_none_nan(r["premature_takeoff_rate"])),
                    "false_landed_rate": fmt_metric(_none_nan(r["false_landed_rate"])),
                    "takeoff_delay_p95_s": fmt_metric(_none_nan(r["takeoff_delay_p95_s"])),
                }
            )
    return rows


def _none_nan(x: Any) -> float:
    return math.nan if x is None else float(x)


def at_airspd(
    rows: Sequence[Mapping[str, str]], af: str, prof: str, airspd: float
) -> list[tuple[float, Mapping[str, str]]]:
    """(VELI_MAX, row) at one LNDFW_AIRSPD_MAX, sorted by VELI_MAX."""
    sel = [
        r
        for r in rows
        if r["airframe"] == af and r["profile"] == prof and _num(r["LNDFW_AIRSPD_MAX"]) == airspd
    ]
    return sorted(((_num(r["LNDFW_VELI_MAX"]), r) for r in sel), key=lambda x: x[0])


def compared_airspd(recs: Sequence[Mapping[str, str]], af: str) -> tuple[float, float]:
    """PX4's default LNDFW_AIRSPD_MAX and the one px4-1.18 recommends for ``af``."""
    rec = next(r for r in recs if r["airframe"] == af and r["profile"] == PROFILES[0])
    return AIRSPD_AT, float(rec["LNDFW_AIRSPD_MAX"])


def headline(rows: Sequence[Mapping[str, str]], recs: Sequence[Mapping[str, str]]) -> list[str]:
    lines = []
    for af in sorted({r["airframe"] for r in rows}):
        for airspd in sorted(set(compared_airspd(recs, af))):
            for prof in PROFILES:
                for v, r in at_airspd(rows, af, prof, airspd):
                    if v not in HEADLINE_VELI:
                        continue
                    tag = f"{af}_{prof}_airspd_{airspd:g}_veli_{v:g}"
                    if r["launch_runs_n"] != "0":
                        lines.append(
                            f"{tag}_premature_takeoff_rate: "
                            f"{_num(r['premature_takeoff_rate']):.3f} "
                            f"({r['premature_takeoff_n']}/{r['launch_runs_n']})"
                        )
                    lines.append(f"{tag}_landing_delay_p95_s: {_num(r['landing_delay_p95_s']):.2f}")
        for rec in recs:
            if rec["airframe"] == af:
                lines.append(
                    f"{af}_{rec['profile']}_recommended: "
                    f"LNDFW_AIRSPD_MAX={rec['LNDFW_AIRSPD_MAX']} "
                    f"LNDFW_VELI_MAX={rec['LNDFW_VELI_MAX']} (qualified {rec['qualified']}, "
                    f"landing delay p95 {_num(rec['landing_delay_p95_s']):.2f} s, "
                    f"premature takeoff {_num(rec['premature_takeoff_rate']):.3f})"
                )
    return lines


def plot(rows: Sequence[Mapping[str, str]], recs: Sequence[Mapping[str, str]], path: Path) -> None:
    plt = pyplot("the px4-main study figure")
    afs = sorted({r["airframe"] for r in rows})
    fig, axes = plt.subplots(len(afs), 3, figsize=(15, 3.2 * len(afs)), squeeze=False)
    styles = {"px4-1.18": ("tab:blue", "o-"), "px4-main": ("tab:red", "s--")}
    xlabel = "LNDFW_VELI_MAX = LNDFW_XYACC_MAX (m/s^2)"
    for i, af in enumerate(afs):
        default, recommended = compared_airspd(recs, af)
        for j, airspd in enumerate((default, recommended)):
            ax = axes[i][j]
            for prof in PROFILES:
                pts = [(v, r) for v, r in at_airspd(rows, af, prof, airspd)]
                if not any(r["launch_runs_n"] != "0" for _, r in pts):
                    continue
                colour, style = styles[prof]
                veli = [v for v, _ in pts]
                ax.plot(veli, [_num(r["premature_takeoff_rate"]) for _, r in pts], style,
                        color=colour, label=prof)  # fmt: skip
                lo = [_num(r["premature_takeoff_rate_lo"]) for _, r in pts]
                hi = [_num(r["premature_takeoff_rate_hi"]) for _, r in pts]
                ax.fill_between(veli, lo, hi, color=colour, alpha=0.12)
            ax.set(
                title=f"{af}: premature takeoff in hand, AIRSPD_MAX {airspd:g}",
                xlabel=xlabel,
                ylabel="rate over hand launches",
                ylim=(-0.02, 1.02),
            )
            if not ax.lines:
                ax.text(0.5, 0.5, "no hand launches", ha="center", transform=ax.transAxes)
        ax = axes[i][2]
        for prof in PROFILES:
            pts = at_airspd(rows, af, prof, recommended)
            colour, style = styles[prof]
            ax.plot([v for v, _ in pts], [_num(r["landing_delay_p95_s"]) for _, r in pts], style,
                    color=colour, label=prof)  # fmt: skip
        ax.set(
            title=f"{af}: landing delay p95, AIRSPD_MAX {recommended:g}",
            xlabel=xlabel,
            ylabel="s after touchdown",
        )
        for ax in axes[i]:
            ax.grid(alpha=0.3)
            if ax.lines:
                ax.legend(fontsize=8)
    fig.suptitle("px4-1.18 vs px4-main on the same flights (AIRSPD_MAX: PX4 default, recommended)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_csv(path: Path, columns: Sequence[str], rows: Sequence[Mapping[str, str]]) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, columns, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--output", default="studies/px4_main", help="output directory")
    ap.add_argument("--runs", type=int, default=DEFAULT_RUNS, help="draws per scenario")
    ap.add_argument("--jobs", type=int, default=None, help="worker processes (default: all)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--resume", action="store_true", help="continue interrupted sweeps")
    ap.add_argument("--report-only", action="store_true", help="only re-read finished sweeps")
    args = ap.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    if not args.report_only:
        run_sweeps(out, args.runs, args.jobs, args.seed, args.resume)
    rows, recs = study_rows(out), recommendation_rows(out)
    write_csv(out / "px4_main_study.csv", STUDY_COLUMNS, rows)
    write_csv(out / "px4_main_recommendations.csv", REC_COLUMNS, recs)
    plot(rows, recs, out / "px4_main_study.png")
    for line in headline(rows, recs):
        print(line)
    print(f"wrote {out / 'px4_main_study.csv'}, px4_main_recommendations.csv, px4_main_study.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
