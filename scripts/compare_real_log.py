"""Simulated runway takeoff vs the bundled real log, phase by phase (the model's calibration check).

Flies :data:`fwland.study.calibration.COMPARISON_FLIGHT` (aerosonde runway takeoff on short
grass, calm air, a long idle and a slow throttle ramp) and measures it like
``tests/data/ulog/fw_f16_v1.11.3_takeoff.ulg`` (RC F-16, PX4 v1.11.3): per phase (rest, motor
running standing, taxi, takeoff roll, air) the raw horizontal and vertical vibration RMS (specific
force minus its 1 s moving average, after the sensor's low-pass), the gyro's, the detector's
filtered horizontal acceleration F_acc (median, p95), and at rest the airspeed and the ground
speed of the velocity estimate. ``tests/integration/test_calibration.py`` keeps the same
comparison with tolerances.

Writes ``<out>/compare_real_log.csv`` (phase, measure, log, sim, sim_over_log) and
``<out>/compare_real_log.png``; prints one ``phase measure: log sim`` line per row.

    python scripts/compare_real_log.py [-o studies/] [--seed 0]
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

from fwland.io.csvformat import fmt_metric
from fwland.io.plotting import have_matplotlib, pyplot
from fwland.study.calibration import PHASES, compare_runway_takeoff

LOG = Path(__file__).resolve().parents[1] / "tests" / "data" / "ulog" / "fw_f16_v1.11.3_takeoff.ulg"
PLOTTED = (
    ("horizontal_m_s2", "horizontal vibration RMS [m/s^2]"),
    ("vertical_m_s2", "vertical vibration RMS [m/s^2]"),
    ("f_acc_median_m_s2", "detector F_acc median [m/s^2]"),
    ("f_acc_p95_m_s2", "detector F_acc p95 [m/s^2]"),
)


def _figure(rows: list[dict[str, object]], path: Path) -> None:
    plt = pyplot("the comparison figure")
    fig, axes = plt.subplots(1, len(PLOTTED), figsize=(4.2 * len(PLOTTED), 3.6))
    for ax, (measure, label) in zip(axes, PLOTTED, strict=True):
        sel = [r for r in rows if r["measure"] == measure]
        phases = [str(r["phase"]) for r in sel]
        x = range(len(sel))
        ax.bar([i - 0.2 for i in x], [float(r["log"]) for r in sel], 0.4, label="real log")
        ax.bar([i + 0.2 for i in x], [float(r["sim"]) for r in sel], 0.4, label="fwland")
        ax.set_xticks(list(x), phases, rotation=30)
        ax.set_title(label, fontsize=9)
    axes[0].legend(fontsize=8)
    fig.suptitle("bundled F-16 log (PX4 v1.11.3) vs simulated aerosonde runway takeoff")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="studies")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    rows, _trace = compare_runway_takeoff(LOG, seed=args.seed)
    rows.sort(key=lambda r: (PHASES.index(str(r["phase"])), str(r["measure"])))
    with (out / "compare_real_log.csv").open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(("phase", "measure", "log", "sim", "sim_over_log"))
        for r in rows:
            w.writerow(
                [r["phase"], r["measure"]]
                + [fmt_metric(float(r[k])) for k in ("log", "sim", "sim_over_log")]
            )
    for r in rows:
        ratio = float(r["sim_over_log"])
        note = "" if math.isnan(ratio) else f"  (x{ratio:.2f})"
        print(f"{r['phase']} {r['measure']}: {float(r['log']):.3f} {float(r['sim']):.3f}{note}")
    if have_matplotlib():
        _figure(rows, out / "compare_real_log.png")
        print(f"figure: {out / 'compare_real_log.png'}")


if __name__ == "__main__":
    main()
