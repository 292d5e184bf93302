"""Benchmark fwland.sim.simulator against bare JSBSim (issue 3).

Prints, measured in this one run:

- ``sim_over_bare_run``: wall time of a full ``approach`` run through
:func:`fwland.sim.simulator.simulate`
  divided by the wall time of the same number of bare ``FGFDMExec.run()`` steps of the same model
  at the same step size (goal <= 1.5);
- ``sim_seconds_per_wall_second_per_core``: simulated seconds per wall-clock second of one
  ``simulate`` call on one core.

Each figure is the best of ``--repeat`` runs (the minimum is the least noisy estimate of cost).
``--wind-m-s`` flies the approach in that 10 m wind with gusts of 0.3 x it and turbulence (the
per-sample gusts and fwland's own surface-layer turbulence below 20 ft then run; the mean wind
profile is applied inside JSBSim every physics step either way).

Usage: python scripts/bench_sim.py [--airframe skywalker_x8] [--repeat 5] [--wind-m-s 5]
"""

from __future__ import annotations

import argparse
import math
import time

import jsbsim

from fwland.sim import simulator as sim
from fwland.sim.airframes import get_airframe
from fwland.sim.plans import PlanContext, plan_flight
from fwland.sim.scenarios import nominal_draw
from fwland.sim.session import Session, initialise


def bare_run_s(airframe: str, steps: int, dt_s: float) -> float:
    """Wall time of ``steps`` bare ``run()`` calls on a fresh instance of the same model."""
    af = get_airframe(airframe)
    sess = Session(af, dt_s, 1)
    draw = nominal_draw(airframe, "approach")
    plan = plan_flight(sess, draw, PlanContext(1.0 / 100.0, 200.0, None))
    initialise(sess, plan.init)
    sess.set("fcs/throttle-cmd-norm", 0.35)
    run = sess.fdm.run
    t0 = time.perf_counter()
    for _ in range(steps):
        run()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--airframe", default="skywalker_x8")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--wind-m-s", type=float, default=0.0)
    args = ap.parse_args()
    jsbsim.FGJSBBase().debug_lvl = 0
    w = args.wind_m_s
    draw = nominal_draw(
        args.airframe,
        "approach",
        wind_u10_m_s=w,
        gust_amplitude_m_s=0.3 * w,
        turbulence_on=w > 0,
    )
    trace = sim.simulate(draw)  # warm-up, and the step count
    phys_hz = float(trace.meta["physics_rate_hz"])
    steps = int(trace.meta["jsbsim_steps"])  # by phase (fwland.sim.simulator.PhysicsRates)
    # Interleaved so that load from other processes hits both alike; best of each.
    best_sim, best_bare = math.inf, math.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        sim.simulate(draw)
        best_sim = min(best_sim, time.perf_counter() - t0)
        best_bare = min(best_bare, bare_run_s(args.airframe, steps, 1.0 / phys_hz))
    sim_s = float(trace.t_s[-1])
    print(f"airframe: {args.airframe}")
    print(f"wind_u10_m_s: {w:.1f}")
    print(f"simulated_s: {sim_s:.2f}")
    print(f"jsbsim_steps: {steps}")
    print(f"physics_rate_hz: {phys_hz:.0f}")
    print(f"sim_wall_s: {best_sim:.4f}")
    print(f"bare_wall_s: {best_bare:.4f}")
    print(f"sim_over_bare_run: {best_sim / best_bare:.3f}")
    print(f"sim_seconds_per_wall_second_per_core: {sim_s / best_sim:.1f}")


if __name__ == "__main__":
    main()
