"""Benchmark the fast detector form on a 10-minute 100 Hz synthetic trace (issue 2).

Prints, each on its own line as ``name: value`` and measured in this one run:

- ``grid_21x21_over_single_point``: run_grid time for a 21 x 21 LNDFW_AIRSPD_MAX x
  LNDFW_VELI_MAX grid divided by run_grid time for one point (goal <= 2);
- ``cycle_points_per_s``: (cycles x points) / s for the 21 x 21 grid;
- the underlying seconds (``filter_pass_s``: the parameter-free float32 filters) and the
  reference's cycles per second for comparison.

The ratio's goal dates from when the filters, run one cycle at a time, dominated a single
point. Since they run through float32 ``lfilter`` (issue 14, ``fwland.detector.fast_landed``)
a single point costs about 8 x less and the 21 x 21 grid about 2.3 x less (measured on this
bench: 67.9 -> 8.7 ms and 106.6 -> 46.9 ms), so the ratio rose to about 5: the grid's own
per-point work did not change, one point got cheaper.

Usage: ``python scripts/bench_detector.py [--repeat N]``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from fwland.core.grid import grid_points
from fwland.core.params import make_params
from fwland.core.seeding import rng
from fwland.detector.fast import run_grid
from fwland.detector.fast_landed import filter_pass, prepare
from fwland.detector.inputs import DetectorInputs
from fwland.detector.reference import run_reference

RATE_HZ = 100.0
DURATION_S = 600.0


def synthetic_trace(duration_s: float = DURATION_S, rate_hz: float = RATE_HZ) -> DetectorInputs:
    """Armed: 2 min on the ground, hand launch, 6 min flying, approach and belly landing."""
    g = rng(0, "bench_detector", "trace")
    n = round(duration_s * rate_hz)
    t = np.arange(n) / rate_hz
    flying = (t > 120.0) & (t < 500.0)
    ramp = np.clip((t - 120.0) / 2.0, 0.0, 1.0) * np.clip((510.0 - t) / 10.0, 0.0, 1.0)
    speed = 16.0 * ramp
    noise = lambda s: g.normal(0.0, s, n)  # noqa: E731
    ax = noise(0.3) + np.where(flying, noise(1.5), 0.0)
    airspeed = speed + noise(0.8)
    return DetectorInputs.from_columns(
        {
            "t_s": t,
            "armed": np.ones(n, dtype=bool),
            "vx_m_s": speed + noise(0.1),
            "vy_m_s": noise(0.1),
            "vz_m_s": noise(0.05) + np.where(flying, noise(0.8), 0.0),
            "airspeed_m_s": airspeed,
            "ax_m_s2": ax,
            "ay_m_s2": noise(0.3),
            "az_m_s2": -9.81 + noise(0.3),
            "wx_rad_s": noise(0.01),
            "wy_rad_s": noise(0.01),
            "wz_rad_s": noise(0.01),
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
    parser.add_argument("--repeat", type=int, default=5, help="best of N timings (default 5)")
    args = parser.parse_args()
    inputs = synthetic_trace()
    base = make_params("px4-1.18")
    grid = {
        "LNDFW_AIRSPD_MAX": np.linspace(2.0, 12.0, 21).tolist(),
        "LNDFW_VELI_MAX": np.linspace(2.0, 12.0, 21).tolist(),
    }
    points = grid_points(base, grid)
    one = (base,)
    short = DetectorInputs.from_columns({k: v[:6000] for k, v in inputs.columns().items()})
    prep = prepare(inputs, base.profile_data)
    gate = prep.armed_in & prep.fresh & ~prep.clamp
    best = _interleaved_best(
        {
            "one": lambda: run_grid(inputs, one),
            "grid": lambda: run_grid(inputs, points),
            "filters": lambda: filter_pass(prep, gate),
            "reference": lambda: run_reference(short, base),
        },
        args.repeat,
    )
    t_one, t_grid, t_ref = best["one"], best["grid"], best["reference"]
    print(f"cycles: {inputs.n}")
    print(f"grid_points: {len(points)}")
    print(f"single_point_s: {t_one:.4f}")
    print(f"filter_pass_s: {best['filters']:.4f}")
    print(f"grid_21x21_s: {t_grid:.4f}")
    print(f"grid_21x21_over_single_point: {t_grid / t_one:.3f}")
    print(f"cycle_points_per_s: {inputs.n * len(points) / t_grid:.4g}")
    print(f"reference_cycles_per_s: {short.n / t_ref:.4g}")


if __name__ == "__main__":
    main()
