"""Hand-launch study: throw strength and in-hand handling vs takeoff delay and premature takeoff.

For each hand-launched airframe, flies calm textbook hand launches (``nominal_draw``) while
varying one thing at a time, and evaluates each trace with the whole LNDFW_VELI_MAX axis at
once (:func:`fwland.study.worker.evaluate_trace`, PX4 defaults otherwise):

- throw strength: ``release_speed_factor`` (release airspeed / stall speed) 0.4 .. 1.4;
- handling: ``carrying`` / ``tilting`` / ``run_up`` at intensity 0 .. 1 (launch detection off,
  so no clamp protects the landed state), 6 s in the hand, with the motor stopped until the
  throw (``motor_in_hand_s`` 0) and running at full throttle for the last 4 s in the hand (its
  vibration reaches the detector's F_acc, docs/sensors.md).

Writes ``<out>/hand_launch_study.csv`` (one row per flight x VELI_MAX) and
``<out>/hand_launch_study.png`` (takeoff delay vs throw strength; premature takeoffs vs
handling intensity), and prints one ``name: value`` line per headline figure.

    python scripts/study_hand_launch.py [-o studies/] [--profile px4-1.18]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from fwland.core.params import make_params, param_specs
from fwland.io.csvformat import fmt_metric, fmt_value
from fwland.sensing.config import SensorConfig
from fwland.sim.airframes import AIRFRAMES
from fwland.sim.scenarios import nominal_draw
from fwland.sim.simulator import simulate
from fwland.study.worker import evaluate_trace

THROW_FACTORS = (0.4, 0.6, 0.8, 1.0, 1.2, 1.4)
HANDLING_MODES = ("carrying", "tilting", "run_up")
MOTOR_IN_HAND_S = (0.0, 4.0)
INTENSITIES = (0.0, 0.25, 0.5, 0.75, 1.0)
PLOT_VELI = (2.0, 4.0, 6.0, 8.0, 14.0, 22.0, 30.0)  # the CSV has every value
COLUMNS = (
    "airframe",
    "experiment",
    "release_speed_factor",
    "handling_mode",
    "handling_intensity",
    "motor_in_hand_s",
    "LNDFW_VELI_MAX",
    "failed_launch",
    "takeoff_delay_s",
    "missed_takeoff",
    "premature_takeoff",
    "disarm_in_hand",
    "false_landed_count",
)


def veli_axis(profile: str) -> tuple[float, ...]:
    """LNDFW_VELI_MAX values from the PX4 minimum to 30 m/s^2 in steps of 2 (within PX4 range)."""
    from fwland.core.params import canonical_name

    spec = param_specs(profile)[canonical_name("LNDFW_VELI_MAX", profile)]
    hi = min(30.0, float(spec.max))
    return tuple(float(v) for v in np.arange(float(spec.min), hi + 1e-9, 2.0))


def flights(airframe: str) -> list[tuple[str, dict[str, Any]]]:
    """(experiment, draw overrides) of the study for one airframe."""
    out: list[tuple[str, dict[str, Any]]] = []
    for f in THROW_FACTORS:
        out.append(("throw", {"release_speed_factor": f}))
    for motor in MOTOR_IN_HAND_S:
        for mode in HANDLING_MODES:
            for x in INTENSITIES:
                out.append(
                    (
                        "handling",
                        {
                            "handling_mode": mode,
                            "handling_intensity": x,
                            "hold_duration_s": 6.0,
                            "launch_detection_on": False,
                            "motor_in_hand_s": motor,
                        },
                    )
                )
    return out


def run_study(profile: str) -> list[dict[str, str]]:
    veli = veli_axis(profile)
    base = make_params(profile)
    points = [base.with_values({"LNDFW_VELI_MAX": v}) for v in veli]
    rows = []
    for airframe, af in AIRFRAMES.items():
        if af.launch != "hand":
            continue
        for experiment, overrides in flights(airframe):
            draw = nominal_draw(airframe, "hand_launch", **overrides)
            trace = simulate(draw)
            drawn = draw.flat()
            m = evaluate_trace(
                trace,
                points,
                sensor=SensorConfig(),
                airspeed_path="px4",
                profile=profile,
                seed=0,
            )
            for i, v in enumerate(veli):
                rows.append(
                    {
                        "airframe": airframe,
                        "experiment": experiment,
                        "release_speed_factor": fmt_value(drawn["release_speed_factor"]),
                        "handling_mode": str(drawn["handling_mode"]),
                        "handling_intensity": fmt_value(drawn["handling_intensity"]),
                        "motor_in_hand_s": fmt_value(drawn["motor_in_hand_s"]),
                        "LNDFW_VELI_MAX": fmt_value(v),
                        "failed_launch": fmt_value(bool(trace.failed_launch)),
                        "takeoff_delay_s": fmt_metric(m.takeoff_delay_s[i]),
                        "missed_takeoff": fmt_value(bool(m.missed_takeoff[i])),
                        "premature_takeoff": fmt_value(bool(m.premature_takeoff[i])),
                        "disarm_in_hand": fmt_value(bool(m.disarm_in_hand[i])),
                        "false_landed_count": str(int(m.false_landed_count[i])),
                    }
                )
    return rows


def plot(rows: list[dict[str, str]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    airframes = sorted({r["airframe"] for r in rows})
    fig, axes = plt.subplots(2, len(airframes), figsize=(5.5 * len(airframes), 8), squeeze=False)
    for j, af in enumerate(airframes):
        mine = [r for r in rows if r["airframe"] == af]
        veli = [v for v in sorted({float(r["LNDFW_VELI_MAX"]) for r in mine}) if v in PLOT_VELI]
        colours = plt.cm.viridis(np.linspace(0, 0.9, len(veli)))
        ax = axes[0][j]
        for v, c in zip(veli, colours, strict=True):
            pts = [
                (float(r["release_speed_factor"]), float(r["takeoff_delay_s"]))
                for r in mine
                if r["experiment"] == "throw"
                and float(r["LNDFW_VELI_MAX"]) == v
                and r["failed_launch"] == "0"
            ]
            if pts:
                ax.plot(*zip(*pts, strict=True), "o-", color=c, label=f"VELI_MAX {v:g}")
        ax.axhline(1.0, color="grey", ls=":", lw=1)
        ax.set(
            title=f"{af}: takeoff delay vs throw",
            xlabel="release speed / stall speed",
            ylabel="takeoff delay after release (s)",
        )
        ax.legend(fontsize=7)
        ax = axes[1][j]
        for v, c in zip(veli, colours, strict=True):
            xs = sorted(
                {float(r["handling_intensity"]) for r in mine if r["experiment"] == "handling"}
            )
            frac = [
                np.mean(
                    [
                        r["premature_takeoff"] == "1"
                        for r in mine
                        if r["experiment"] == "handling"
                        and float(r["LNDFW_VELI_MAX"]) == v
                        and float(r["handling_intensity"]) == x
                    ]
                )
                for x in xs
            ]
            ax.plot(xs, frac, "o-", color=c, label=f"VELI_MAX {v:g}")
        ax.set(
            title=f"{af}: premature takeoff in hand",
            xlabel="handling intensity (0..1)",
            ylabel="fraction of handling modes",
            ylim=(-0.05, 1.05),
        )
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def headline(rows: list[dict[str, str]]) -> list[str]:
    lines = []
    for af in sorted({r["airframe"] for r in rows}):
        mine = [r for r in rows if r["airframe"] == af]
        failed = sorted(
            {
                float(r["release_speed_factor"])
                for r in mine
                if r["experiment"] == "throw" and r["failed_launch"] == "1"
            }
        )
        lines.append(
            f"{af}_failed_launch_at_release_speed_factor: "
            f"{','.join(f'{x:g}' for x in failed) or 'none'}"
        )
        for v in sorted({float(r["LNDFW_VELI_MAX"]) for r in mine}):
            sel = [r for r in mine if float(r["LNDFW_VELI_MAX"]) == v]
            prem = [r["premature_takeoff"] == "1" for r in sel if r["experiment"] == "handling"]
            for motor in MOTOR_IN_HAND_S:
                pm = [
                    r["premature_takeoff"] == "1"
                    for r in sel
                    if r["experiment"] == "handling" and float(r["motor_in_hand_s"]) == motor
                ]
                state = "running" if motor > 0 else "stopped"
                lines.append(
                    f"{af}_veli_{v:g}_premature_takeoff_rate_motor_{state}: {np.mean(pm):.3f}"
                )
            delays = [
                float(r["takeoff_delay_s"])
                for r in sel
                if r["experiment"] == "throw" and r["failed_launch"] == "0"
            ]
            worst = max(delays) if delays else math.nan
            lines.append(f"{af}_veli_{v:g}_premature_takeoff_rate: {np.mean(prem):.3f}")
            lines.append(f"{af}_veli_{v:g}_max_takeoff_delay_s: {worst:.3f}")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--output", default="studies", help="output directory")
    ap.add_argument("--profile", default="px4-1.18")
    args = ap.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    rows = run_study(args.profile)
    with open(out / "hand_launch_study.csv", "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    plot(rows, out / "hand_launch_study.png")
    for line in headline(rows):
        print(line)
    print(f"wrote {out / 'hand_launch_study.csv'} and {out / 'hand_launch_study.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
