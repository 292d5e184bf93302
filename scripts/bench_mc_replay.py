"""Benchmark ``fwland replay`` on the bundled multicopter logs: the cost of a what-if grid.

Prints, each on its own line as ``name: value`` and measured in this one run, per log:

- ``<log> replay_s``: one replay (parse, map, hold, detector, comparison), best of N;
- ``<log> grid_21x21_s``: the same replay with a 21 x 21 LNDMC_Z_VEL_MAX x LNDMC_ROT_MAX grid;
- ``<log> grid_over_replay``: their ratio.

Usage: ``python scripts/bench_mc_replay.py [--repeat N]``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from fwland.logs.dispatch import replay_log

LOGS = ("mc_quad_sitl_v1.15.0.ulg", "mc_quad_v1.15.1_battery_brownout.ulg", "mc_quad_v1.16.1.ulg")
DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "ulog"
GRID = {
    "LNDMC_Z_VEL_MAX": tuple(float(x) for x in np.round(np.linspace(0.1, 0.5, 21), 4)),
    "LNDMC_ROT_MAX": tuple(float(x) for x in np.round(np.linspace(5.0, 45.0, 21), 4)),
}


def best(repeat: int, path: Path, grid: dict[str, tuple[float, ...]] | None = None) -> float:
    """The fastest of ``repeat`` replays of ``path`` (with ``grid``), in seconds."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        replay_log(path, grid=grid)
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    for name in LOGS:
        path = DATA / name
        one = best(args.repeat, path)
        grid = best(args.repeat, path, GRID)
        print(f"{name} replay_s: {one:.3f}")
        print(f"{name} grid_21x21_s: {grid:.3f}")
        print(f"{name} grid_over_replay: {grid / one:.2f}")


if __name__ == "__main__":
    main()
