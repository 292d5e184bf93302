"""Cost of the margins (fwland.metrics.margins) next to the detector grid they accompany.

One flight-like synthetic run (tests/property/margin_cases.py: an approach, a hand launch,
parked in wind) at 100 Hz, a ``--points`` grid of LNDFW_AIRSPD_MAX x LNDFW_VELI_MAX; prints,
measured in this one run (best of ``--repeat``):

- ``grid_s``: :func:`fwland.detector.fast.run_grid` for the grid;
- ``margins_s``: :func:`fwland.metrics.margin_axes.margin_signals` + :func:`run_margins`
  (5 events x 5 axes) for the same grid;
- ``margins_over_grid``: their ratio.

Usage: ``python scripts/bench_margins.py [--points 400] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fwland.core.params import make_params
from fwland.detector.fast import run_grid
from fwland.metrics.margin_axes import margin_signals
from fwland.metrics.margins import run_margins
from tests.property.margin_cases import KINDS, make_case


def best(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    side = max(1, math.isqrt(args.points))
    pts = [
        make_params("px4-1.18", {"LNDFW_AIRSPD_MAX": a, "LNDFW_VELI_MAX": b})
        for a in np.linspace(3.0, 12.0, side)
        for b in np.linspace(2.0, 12.0, side)
    ]
    for kind in KINDS:
        case = make_case(3, kind)
        grid_s = best(lambda c=case: run_grid(c.inputs, pts), args.repeat)
        margins_s = best(
            lambda c=case: run_margins(margin_signals(c.inputs, "px4-1.18"), c.truth, pts),
            args.repeat,
        )
        print(f"{kind}: cycles {case.inputs.n} points {len(pts)}")
        print(f"  grid_s: {grid_s:.4f}")
        print(f"  margins_s: {margins_s:.4f}")
        print(f"  margins_over_grid: {margins_s / grid_s:.1f}")


if __name__ == "__main__":
    main()
