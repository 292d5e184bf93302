"""Benchmark the sweep (issues 5 and 6); one ``name: value`` line per figure.

* ``grid_21x21_over_single_point``: wall time of a sweep with a 21 x 21 detector grid divided
  by the same sweep with a single grid point (goal <= 1.3: the grid is nearly free).
* ``jobs2_speedup``: wall time with ``--jobs 1`` divided by ``--jobs 2`` (goal >= 1.7).
* From ``scripts/bench_sweep_scale.py`` (unless ``--no-scale``): ``peak_memory_ratio_10x_runs``
  (goal <= 1.3) and ``dask_overhead_ratio`` (local 2-worker dask cluster vs process pool).

Everything goes through :func:`fwland.study.sweep.run_sweep` (JSBSim runs included), like
``fwland sweep`` would; output goes to temporary directories.

    python scripts/bench_sweep.py [--airframe skywalker_x8] [--runs 15] [--no-scale]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from fwland.core.grid import parse_grid
from fwland.study.plan import SweepConfig
from fwland.study.sweep import run_sweep

GRID_21 = parse_grid(["LNDFW_AIRSPD_MAX=2:12:0.5", "LNDFW_VELI_MAX=2:12:0.5"])
GRID_1 = parse_grid(["LNDFW_AIRSPD_MAX=6", "LNDFW_VELI_MAX=8"])


def timed_sweep(**kw: object) -> float:
    """Wall time (s) of one sweep into a fresh temporary directory."""
    with tempfile.TemporaryDirectory(prefix="fwland-bench-") as tmp:
        cfg = SweepConfig(**kw, output_dir=str(Path(tmp) / "reports"))  # type: ignore[arg-type]
        t0 = time.perf_counter()
        run_sweep(cfg)
        return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--airframe", default="skywalker_x8")
    ap.add_argument("--runs", type=int, default=15, help="draws per scenario")
    ap.add_argument("--no-scale", action="store_true", help="skip the memory and dask figures")
    args = ap.parse_args(argv)
    common = {"airframes": (args.airframe,), "runs": args.runs, "seed": 11}
    single = timed_sweep(**common, grid=GRID_1, jobs=1)
    grid = timed_sweep(**common, grid=GRID_21, jobs=1)
    print(f"sweep_single_point_s: {single:.2f}")
    print(f"sweep_grid_21x21_s: {grid:.2f}")
    print(f"grid_21x21_over_single_point: {grid / single:.3f}")
    two = timed_sweep(**common, grid=GRID_21, jobs=2)
    print(f"sweep_grid_21x21_jobs2_s: {two:.2f}")
    print(f"jobs2_speedup: {grid / two:.3f}")
    if not args.no_scale:
        import bench_sweep_scale  # run as a script, this directory is first on sys.path

        figures = {**bench_sweep_scale.scale_figures(), **bench_sweep_scale.dask_figures()}
        for name, value in figures.items():
            print(f"{name}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
