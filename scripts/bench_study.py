"""Benchmark (issue 14): a study of one airframe at scale, ``fwland sweep --jobs 2``.

Prints one ``name: value`` line per figure, all measured in this run:

* ``flights_per_s_jobs2``: flights per second of wall time of a sweep of ``--flights`` flights
  of one airframe (all its scenarios, default grid, both airspeed paths, ``--jobs 2``), from
  the start of the sweep to its return (planning, flying, reports). Goal: >= 16.7.
* ``minutes_for_10000_flights``: 10 000 / that rate / 60 (measured, not extrapolated from a
  single flight; the issue asks for at least 2000 flights). Goal: <= 10.
* ``peak_rss_ratio_10x``: peak RSS (summed over the sweep process and its workers, sampled
  every 50 ms; the main process's and the workers' peaks are printed too) of the sweep of
  ``--flights`` flights divided by that of a sweep of a tenth as many, both in fresh
  interpreters in this run. Goal: <= 1.3. At the default ``--flights 2000`` this is 2000 vs
  200 flights, the proxy for 10 000 vs 1000: what grows with the number of flights is the run
  store's index and the aggregators' per-run delays (4 delays x points x 8 bytes per flight
  and airspeed path, 16 kB on the default grid), so the ratio at a smaller size bounds the
  larger one's only when the fixed part dominates at both.
* ``report_phase_share``: the report phase (after the last flight is stored: reading the run
  store, the per-run tables, aggregates, heat maps, JSON) over the sweep's wall time. Goal:
  below 0.1.
* ``physics_hz``: the JSBSim rates the sweep flew, contact / air / rest
  (:data:`fwland.sim.simulator.DEFAULT_PHYSICS`).
* The floor JSBSim sets (``--floor-flights`` of the large sweep's draws, every k-th task, flown
  one after the other in this process, by the worker's own ``run_sim_point``):
  ``worker_s_per_flight`` (all of a flight's work in a worker), ``jsbsim_s_per_flight`` (the
  part inside ``FGFDMExec.run()``, the integration itself, timed call by call by
  ``profile_flights.timed_jsbsim``; the timer adds well under 1 %), ``jsbsim_share`` and
  ``ceiling_flights_per_s_jobs2`` = jobs / ``jsbsim_s_per_flight``: the rate a sweep would
  reach at these physics rates if everything but JSBSim's own integration cost nothing;
  ``python_budget_s_per_flight`` = jobs / 16.7 - ``jsbsim_s_per_flight``, what the goal leaves
  per flight for the pilot, the loop, sensors, detector, metrics and the parent together.

Each sweep runs in a fresh interpreter (``python -c``) so its memory and time are its own.
The machine must be otherwise idle for the rates to mean anything.

    python scripts/bench_study.py [--flights 2000] [--airframe skywalker_x8] [--jobs 2]
        [--floor-flights 200]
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
from profile_flights import timed_jsbsim  # run as a script, this directory is first on sys.path

from fwland.sim.simulator import DEFAULT_PHYSICS
from fwland.study import worker
from fwland.study.plan import SweepConfig, plan_sweep

GOAL_FLIGHTS_PER_S = 16.7

CHILD = (
    "import json, sys, time\n"
    "from fwland.study.plan import SweepConfig\n"
    "from fwland.study.sweep import run_sweep\n"
    "cfg = json.loads(sys.argv[1])\n"
    "last = [0.0]\n"
    "def progress(done, total):\n"
    "    last[0] = time.perf_counter()\n"
    "t0 = time.perf_counter()\n"
    "res = run_sweep(SweepConfig(**cfg), progress)\n"
    "t1 = time.perf_counter()\n"
    "print(json.dumps({'wall_s': t1 - t0, 'report_s': t1 - last[0], 'flights': res.n_runs,\n"
    "                  'failed': res.n_failed}))\n"
)


def _rss_bytes(proc: psutil.Process) -> tuple[int, int]:
    """(RSS of ``proc``, summed RSS of its descendants)."""
    own = proc.memory_info().rss
    children = 0
    for p in proc.children(recursive=True):
        with contextlib.suppress(psutil.NoSuchProcess, psutil.AccessDenied):
            children += p.memory_info().rss
    return own, children


def run_sweep_measured(config: dict[str, Any], poll_s: float = 0.05) -> dict[str, Any]:
    """One sweep in a fresh interpreter: its timing line, plus ``peak_rss_mb`` and the size of
    the per-run tables it wrote."""
    with tempfile.TemporaryDirectory(prefix="fwland-bench-") as tmp:
        out = Path(tmp) / "reports"
        cfg = {**config, "output_dir": str(out)}
        popen = subprocess.Popen(
            [sys.executable, "-c", CHILD, json.dumps(cfg)], stdout=subprocess.PIPE, text=True
        )
        proc = psutil.Process(popen.pid)
        peak = peak_main = peak_workers = 0
        while popen.poll() is None:
            with contextlib.suppress(psutil.NoSuchProcess):
                own, children = _rss_bytes(proc)
                peak = max(peak, own + children)
                peak_main, peak_workers = max(peak_main, own), max(peak_workers, children)
            time.sleep(poll_s)
        stdout, _ = popen.communicate()
        if popen.returncode != 0:
            raise SystemExit(f"sweep failed with exit code {popen.returncode}")
        result: dict[str, Any] = json.loads(stdout.strip().splitlines()[-1])
        result["peak_rss_mb"] = peak / 1e6
        result["peak_rss_main_mb"] = peak_main / 1e6
        result["peak_rss_workers_mb"] = peak_workers / 1e6
        result["files_mb"] = {
            p.name: p.stat().st_size / 1e6 for p in out.iterdir() if "_runs." in p.name
        }
    return result


def jsbsim_floor(config: dict[str, Any], n_flights: int) -> dict[str, float]:
    """Every k-th task of the sweep ``config`` (``n_flights`` of them) through the worker's
    ``run_sim_point`` in this process: seconds per flight in all and inside JSBSim's
    ``run()``."""
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_sweep(SweepConfig(**{**config, "output_dir": tmp}))
    tasks = list(plan.tasks())
    picked = tasks[:: max(1, len(tasks) // max(1, n_flights))][:n_flights]
    worker.run_sim_point(picked[0])  # imports and caches: not counted
    with timed_jsbsim() as spent:
        t0 = time.perf_counter()
        for task in picked:
            worker.run_sim_point(task)
        total = time.perf_counter() - t0
    n = len(picked)
    return {"flights": n, "worker_s": total / n, "jsbsim_s": spent[0] / n}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--flights", type=int, default=2000, help="flights of the large sweep")
    ap.add_argument("--airframe", default="skywalker_x8")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--floor-flights", type=int, default=200, help="flights of the JSBSim floor")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_sweep(SweepConfig(airframes=(args.airframe,), output_dir=tmp))
    n_sc = len(plan.scenarios[args.airframe])
    runs = max(1, round(args.flights / n_sc))
    small_runs = max(1, round(runs / 10))
    base = {"airframes": [args.airframe], "jobs": args.jobs, "task_timeout_s": None}
    small = run_sweep_measured({**base, "runs": small_runs})
    large = run_sweep_measured({**base, "runs": runs})
    floor = jsbsim_floor({**base, "runs": runs}, args.floor_flights)
    rate = large["flights"] / large["wall_s"]
    print(f"airframe: {args.airframe}; scenarios: {n_sc}; jobs: {args.jobs}")
    print(f"flights_small: {small['flights']} ({small['failed']} failed)")
    print(f"flights_large: {large['flights']} ({large['failed']} failed)")
    print(f"wall_s_large: {large['wall_s']:.1f}")
    print(f"physics_hz: {DEFAULT_PHYSICS.label()} (contact / air / rest)")
    print(f"flights_per_s_jobs2: {rate:.2f}")
    print(f"minutes_for_10000_flights: {10000 / rate / 60:.1f}")
    print(f"peak_rss_mb_small: {small['peak_rss_mb']:.0f}")
    print(f"peak_rss_mb_large: {large['peak_rss_mb']:.0f}")
    for part in ("main", "workers"):
        k = f"peak_rss_{part}_mb"
        print(f"{k}_small_large: {small[k]:.0f} {large[k]:.0f}")
    print(f"peak_rss_ratio_10x: {large['peak_rss_mb'] / small['peak_rss_mb']:.2f}")
    print(f"report_s_large: {large['report_s']:.2f}")
    print(f"report_phase_share: {large['report_s'] / large['wall_s']:.3f}")
    for name, mb in sorted(large["files_mb"].items()):
        print(f"file_mb {name}: {mb:.2f}")
    print(f"floor_flights: {floor['flights']:.0f} (one process, one after the other)")
    print(f"worker_s_per_flight: {floor['worker_s']:.4f}")
    print(f"jsbsim_s_per_flight: {floor['jsbsim_s']:.4f}")
    print(f"jsbsim_share: {floor['jsbsim_s'] / floor['worker_s']:.3f}")
    print(f"ceiling_flights_per_s_jobs{args.jobs}: {args.jobs / floor['jsbsim_s']:.2f}")
    budget = args.jobs / GOAL_FLIGHTS_PER_S - floor["jsbsim_s"]
    print(f"python_budget_s_per_flight: {budget:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
