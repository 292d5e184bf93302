"""Where a sweep run's time goes (issue 14): cProfile over a few flights of the default study,
split into the stages of :func:`fwland.study.worker.run_sim_point`.

JSBSim's own methods are compiled (Cython) and invisible to cProfile, so the script wraps the
session's ``fdm`` in a thin Python proxy whose ``run`` is timed as a Python function (its
overhead, one Python call per JSBSim step, is a few per cent and is counted as JSBSim).

Stages: ``jsbsim`` (the integration steps, preroll included), ``pilot`` (the built-in pilot and
the hand), ``loop`` (the rest of the stepping loop: recording the rows, wind and gust inputs,
launch detection), ``trace`` (building the Trace from the rows), ``setup`` (loading the model,
the plan, the initial conditions), ``sensors`` (trace -> detector inputs, both airspeed paths),
``detector`` (the detector over the grid), ``metrics`` (truth and per-point metrics), ``other``.

    python scripts/profile_flights.py [--runs 2] [--every 2] [--top 25]
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import pstats
import sys
import tempfile
import time
from collections.abc import Iterator
from typing import Any

from fwland.sim import session as session_mod
from fwland.study.plan import SweepConfig, plan_sweep
from fwland.study.worker import run_sim_point


class TimedFdm:
    """``FGFDMExec`` with a Python-level ``run`` (visible to cProfile) that adds its own wall
    time to ``spent[0]`` (the two clock reads add well under 1 % to a step)."""

    def __init__(self, fdm: Any, spent: list[float]) -> None:
        self._fdm = fdm
        self._spent = spent

    def run(self) -> bool:
        t0 = time.perf_counter()
        ok = self._fdm.run()
        self._spent[0] += time.perf_counter() - t0
        return bool(ok)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._fdm, name)

    def __getitem__(self, name: str) -> Any:
        return self._fdm[name]

    def __setitem__(self, name: str, value: float) -> None:
        self._fdm[name] = value


@contextlib.contextmanager
def timed_jsbsim() -> Iterator[list[float]]:
    """Meanwhile every new session's ``fdm`` is a :class:`TimedFdm`; yields the seconds spent
    in ``run()`` so far (``[s]``)."""
    spent = [0.0]
    init = session_mod.Session.__init__

    def wrapped(self: Any, *a: Any, **kw: Any) -> None:
        init(self, *a, **kw)
        self.fdm = TimedFdm(self.fdm, spent)

    session_mod.Session.__init__ = wrapped  # type: ignore[method-assign]
    try:
        yield spent
    finally:
        session_mod.Session.__init__ = init  # type: ignore[method-assign]


#: stage -> (module file suffix, function name) whose cumulative time is the stage's.
STAGES: dict[str, tuple[tuple[str, str], ...]] = {
    "jsbsim": (("profile_flights.py", "run"),),
    "pilot": (
        ("sim/pilot_modes.py", "update"),
        ("sim/pilot_hand.py", "update"),
        ("sim/pilot_hand.py", "hand_sample"),
        ("sim/pilot.py", "launch_detected"),
    ),
    "trace": (("sim/record.py", "build_trace"),),
    "sensors": (("sensing/cycles.py", "build_detector_inputs_paths"),),
    "detector": (("detector/fast.py", "run_grid"),),
    "metrics": (("metrics/fast.py", "run_metrics"), ("metrics/truth.py", "truth_at")),
}


def breakdown(stats: pstats.Stats, total_s: float) -> dict[str, float]:
    """Seconds per stage (cumulative times of the stage's functions; nested calls of one stage
    inside another are not double counted because the stages do not nest)."""
    out = dict.fromkeys(STAGES, 0.0)
    fly_s = simulate_s = 0.0
    raw: dict[Any, Any] = stats.stats  # type: ignore[attr-defined]
    for (file, _line, func), (_cc, _nc, _tt, ct, _callers) in raw.items():
        for stage, keys in STAGES.items():
            if any(file.endswith(suffix) and func == name for suffix, name in keys):
                out[stage] += ct
        if file.endswith("sim/loop.py") and func == "fly":
            fly_s += ct
        if file.endswith("sim/simulator.py") and func == "simulate":
            simulate_s += ct
    # the loop's own work: fly minus what it calls into JSBSim and the pilot (JSBSim's preroll
    # steps are in simulate, outside fly: counted once under jsbsim, removed from setup)
    jsb_in_fly = out["jsbsim"]  # nearly all: the preroll is a short stretch
    out["loop"] = max(0.0, fly_s - jsb_in_fly - out["pilot"])
    out["setup"] = max(0.0, simulate_s - fly_s - out["trace"])
    out["other"] = max(0.0, total_s - sum(out.values()))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=2, help="draws per airframe and scenario")
    ap.add_argument("--every", type=int, default=1, help="fly every n-th task only")
    ap.add_argument("--top", type=int, default=0, help="also print the top N functions")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_sweep(SweepConfig(runs=args.runs, output_dir=tmp))
    tasks = list(plan.tasks())[:: args.every]
    prof = cProfile.Profile()
    with timed_jsbsim():
        t0 = time.perf_counter()
        prof.enable()
        for task in tasks:
            run_sim_point(task)
        prof.disable()
        total = time.perf_counter() - t0
    stats = pstats.Stats(prof)
    parts = breakdown(stats, total)
    print(f"flights: {len(tasks)}; {total:.2f} s under cProfile ({len(tasks) / total:.2f}/s)")
    for stage, s in sorted(parts.items(), key=lambda kv: -kv[1]):
        print(f"  {stage:<9}{s:8.2f} s  {100 * s / total:5.1f} %")
    if args.top:
        stats.sort_stats("tottime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())
