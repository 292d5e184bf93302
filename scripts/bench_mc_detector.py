"""Benchmark the multicopter detector's fast form on a 10-minute 100 Hz synthetic trace.

Prints, each on its own line as ``name: value`` and measured in this one run:

- ``grid_21x21_over_single_point``: run_mc_grid time for a 21 x 21 LNDMC_Z_VEL_MAX x
  LNDMC_ROT_MAX grid divided by run_mc_grid time for one point;
- ``grid_over_441_references``: the grid time divided by 441 reference runs (estimated from the
  reference's cycles per second, measured on one minute of the trace);
- the underlying seconds, the fixed-point passes the grid needed, its reference fallbacks, and
  the reference's cycles per second.

Usage: ``python scripts/bench_mc_detector.py [--repeat N] [--profile px4-mc-1.16]``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from fwland.core.grid import grid_points
from fwland.core.params import make_params
from fwland.core.seeding import rng
from fwland.detector.mc_fast import run_mc_grid
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_reference import run_mc_reference

RATE_HZ = 100.0
DURATION_S = 600.0


def synthetic_trace(duration_s: float = DURATION_S, rate_hz: float = RATE_HZ) -> MulticopterInputs:
    """Five position-mode flights of a quadcopter: arm, take off, hover and move, descend on a
    0.7 m/s setpoint, touch down, idle, disarm by stick 8 s after touchdown, re-arm."""
    g = rng(0, "bench_mc_detector", "trace")
    n = round(duration_s * rate_hz)
    t = np.arange(n) / rate_hz
    period = duration_s / 5
    phase = t % period  # s into the current flight
    arm = (phase > 5.0) & (phase < period - 6.0)
    up = (phase > 8.0) & (phase < period - 30.0)  # in the air
    descent = (phase > period - 45.0) & (phase < period - 30.0)
    hover = 0.5 + 0.03 * np.sin(2 * np.pi * t / 7.0)
    thrust = np.where(up, hover, np.where(arm, 0.08, 0.0)) + g.normal(0, 0.01, n)
    vz = np.where(descent, 0.7, np.where(up & (phase < 14.0), -1.5, 0.0)) + g.normal(0, 0.05, n)
    vz = np.where(up, vz + g.normal(0, 0.2, n), vz)
    vx = np.where(up, 3.0 * np.sin(2 * np.pi * t / 40.0), 0.0) + g.normal(0, 0.05, n)
    gyro = np.where(up, 0.15, 0.02)
    return MulticopterInputs.from_columns(
        {
            "t_s": t,
            "armed": arm,
            "thrust_norm": np.clip(thrust, 0.0, 1.0),
            "hte_hover_thrust_norm": np.full(n, 0.5),
            "hte_valid": up & (phase > 20.0),
            "vx_m_s": vx,
            "vy_m_s": g.normal(0, 0.05, n),
            "vz_m_s": vz,
            "wx_rad_s": g.normal(0, 1, n) * gyro,
            "wy_rad_s": g.normal(0, 1, n) * gyro,
            "wz_rad_s": g.normal(0, 1, n) * gyro,
            "ax_m_s2": g.normal(0, 0.3, n),
            "ay_m_s2": g.normal(0, 0.3, n),
            "az_m_s2": -9.81 + g.normal(0, 0.3, n),
            "climb_rate_control": np.ones(n, dtype=bool),
            "vz_sp_m_s": np.where(descent | (~up & arm), 0.7, 0.0),
        }
    )


def _interleaved_best(fns: dict[str, Callable[[], object]], repeat: int) -> dict[str, float]:
    """Best wall time of each function, alternating them so machine load hits all alike."""
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(repeat):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - t0)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of N timings (default 3)")
    parser.add_argument("--profile", default="px4-mc-1.16", help="multicopter profile")
    args = parser.parse_args()
    inputs = synthetic_trace()
    base = make_params(args.profile)
    grid = {
        "LNDMC_Z_VEL_MAX": np.linspace(0.1, 0.6, 21).tolist(),
        "LNDMC_ROT_MAX": np.linspace(5.0, 45.0, 21).tolist(),
    }
    points = grid_points(base, grid)
    short = MulticopterInputs.from_columns({k: v[:6000] for k, v in inputs.columns().items()})
    result = run_mc_grid(inputs, points)
    best = _interleaved_best(
        {
            "one": lambda: run_mc_grid(inputs, (base,)),
            "grid": lambda: run_mc_grid(inputs, points),
            "reference": lambda: run_mc_reference(short, base),
        },
        args.repeat,
    )
    t_one, t_grid, t_ref = best["one"], best["grid"], best["reference"]
    ref_cps = short.n / t_ref
    print(f"profile: {args.profile}")
    print(f"cycles: {inputs.n}")
    print(f"grid_points: {len(points)}")
    print(f"landings_at_default: {int(np.sum(np.diff(result.landed[:, 220].astype(int)) > 0))}")
    print(f"grid_passes: {result.passes}")
    print(f"grid_reference_points: {result.reference_points}")
    print(f"single_point_s: {t_one:.4f}")
    print(f"grid_21x21_s: {t_grid:.4f}")
    print(f"grid_21x21_over_single_point: {t_grid / t_one:.3f}")
    print(f"grid_over_441_references: {t_grid / (len(points) * inputs.n / ref_cps):.5f}")
    print(f"cycle_points_per_s: {inputs.n * len(points) / t_grid:.4g}")
    print(f"reference_cycles_per_s: {ref_cps:.4g}")


if __name__ == "__main__":
    main()
