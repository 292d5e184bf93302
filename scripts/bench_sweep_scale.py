"""Benchmark (issue 6): sweep memory against the number of runs, and dask overhead.

Prints one ``name: value`` line per figure:

* ``peak_memory_ratio_10x_runs``: peak memory (RSS summed over the sweep process and its
  workers, sampled every 20 ms) of a sweep with 10 x more runs divided by the smaller one.
  Goal: at most 1.3 (memory does not grow with the number of runs).
* ``dask_overhead_ratio``: wall time of the same sweep with ``--executor dask`` on a local
  2-worker cluster (cluster start included) divided by the 2-process pool. Also the per-task
  executor overhead on trivial tasks, which shows the fixed cost without JSBSim.

Each sweep runs in a fresh interpreter (``python -c``) so its memory is its own.
``scripts/bench_sweep.py`` calls :func:`scale_figures` and :func:`dask_figures`; run alone:

    python scripts/bench_sweep_scale.py [--airframe zagi] [--scenario approach] [--runs 2]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import psutil  # type: ignore[import-untyped]

SWEEP_CODE = (
    "import json, sys\n"
    "from fwland.study.plan import SweepConfig\n"
    "from fwland.study.sweep import run_sweep\n"
    "run_sweep(SweepConfig(**json.loads(sys.argv[1])))\n"
)


def _tree_rss_bytes(proc: psutil.Process) -> int:
    total = 0
    for p in [proc, *proc.children(recursive=True)]:
        with contextlib.suppress(psutil.NoSuchProcess, psutil.AccessDenied):
            total += p.memory_info().rss
    return total


def run_measured(config: dict[str, Any], poll_s: float = 0.02) -> tuple[float, float]:
    """Run one sweep in a fresh interpreter: (wall time s, peak tree RSS MB)."""
    with tempfile.TemporaryDirectory(prefix="fwland-bench-") as out:
        cfg = {**config, "output_dir": str(Path(out) / "reports")}
        t0 = time.perf_counter()
        popen = subprocess.Popen([sys.executable, "-c", SWEEP_CODE, json.dumps(cfg)])
        proc = psutil.Process(popen.pid)
        peak = 0
        while popen.poll() is None:
            try:
                peak = max(peak, _tree_rss_bytes(proc))
            except psutil.NoSuchProcess:
                break
            time.sleep(poll_s)
        wall = time.perf_counter() - t0
        if popen.returncode != 0:
            raise RuntimeError(f"sweep {cfg} failed with exit code {popen.returncode}")
    return wall, peak / 1e6


def scale_figures(
    airframe: str = "zagi", scenario: str = "approach", runs: int = 2, jobs: int = 2
) -> dict[str, float]:
    """Peak memory of ``runs`` and ``10 * runs`` runs (same grid, same jobs) and their ratio."""
    base = {"airframes": [airframe], "scenarios": [scenario], "jobs": jobs, "seed": 1}
    _, small = run_measured({**base, "runs": runs})
    _, large = run_measured({**base, "runs": 10 * runs})
    return {
        f"sweep_peak_memory_mb_{runs}_runs": round(small, 1),
        f"sweep_peak_memory_mb_{10 * runs}_runs": round(large, 1),
        "peak_memory_ratio_10x_runs": round(large / small, 3),
    }


def dask_figures(
    airframe: str = "zagi", scenario: str = "approach", runs: int = 8
) -> dict[str, float]:
    """Wall time of one sweep on a local 2-worker dask cluster vs the 2-process pool."""
    base = {"airframes": [airframe], "scenarios": [scenario], "jobs": 2, "runs": runs, "seed": 1}
    t_process, _ = run_measured({**base, "executor": "process"})
    t_dask, _ = run_measured({**base, "executor": "dask"})
    return {
        "sweep_wall_s_process_2": round(t_process, 2),
        "sweep_wall_s_dask_local_2": round(t_dask, 2),
        "dask_overhead_ratio": round(t_dask / t_process, 3),
    }


def _noop(x: int) -> int:
    return x


def executor_overhead_figures(n_tasks: int = 400) -> dict[str, float]:
    """Per-task overhead (ms) of each executor on trivial tasks, and dask cluster start-up."""
    from fwland.study.dask_pool import DaskExecutor
    from fwland.study.process_pool import ProcessExecutor

    out: dict[str, float] = {}
    with ProcessExecutor(2) as pool:
        list(pool.imap_unordered(_noop, range(4)))  # workers started
        t0 = time.perf_counter()
        list(pool.imap_unordered(_noop, range(n_tasks)))
        out["executor_overhead_ms_per_task_process_2"] = round(
            1e3 * (time.perf_counter() - t0) / n_tasks, 3
        )
    t0 = time.perf_counter()
    with DaskExecutor(jobs=2) as dask_ex:
        list(dask_ex.imap_unordered(_noop, range(4)))
        out["dask_local_cluster_start_s"] = round(time.perf_counter() - t0, 2)
        t0 = time.perf_counter()
        list(dask_ex.imap_unordered(_noop, range(n_tasks)))
        out["executor_overhead_ms_per_task_dask_2"] = round(
            1e3 * (time.perf_counter() - t0) / n_tasks, 3
        )
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--airframe", default="zagi")
    ap.add_argument("--scenario", default="approach")
    ap.add_argument("--runs", type=int, default=2, help="runs of the small sweep (10x for large)")
    ap.add_argument("--dask-runs", type=int, default=8)
    ap.add_argument("--executors-only", action="store_true", help="skip the JSBSim sweeps")
    args = ap.parse_args(argv)
    figures = executor_overhead_figures()
    if not args.executors_only:
        figures |= scale_figures(args.airframe, args.scenario, args.runs)
        figures |= dask_figures(args.airframe, args.scenario, args.dask_runs)
    for name, value in figures.items():
        print(f"{name}: {value}", flush=True)


if __name__ == "__main__":
    main()
