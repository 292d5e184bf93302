"""Benchmark the ULog pre-scan against pyulog's parse on each bundled log (issue 15).

Prints, per log in tests/data/ulog and measured in this one run (best of ``--repeat``):

- ``scan_ms``: fwland.logs.ulog_scan.scan_ulog (read the file, walk and check every message);
- ``pyulog_ms``: pyulog.ULog on the same file (what fwland runs after the scan);
- ``scan_over_pyulog``: their ratio, the share the scan adds to reading a log.

Usage: ``python scripts/bench_ulog_scan.py [--repeat N]``
"""

from __future__ import annotations

import argparse
import contextlib
import io
import time
from collections.abc import Callable
from pathlib import Path

from fwland.logs import ulog_scan

LOG_DIR = Path(__file__).resolve().parents[1] / "tests" / "data" / "ulog"


def best_s(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    import pyulog

    def parse(path: Path) -> object:
        with contextlib.redirect_stdout(io.StringIO()):
            return pyulog.ULog(str(path))

    for path in sorted(LOG_DIR.glob("*.ulg")):
        res = ulog_scan.scan_ulog(path)
        scan = best_s(lambda p=path: ulog_scan.scan_ulog(p), args.repeat)
        ref = best_s(lambda p=path: parse(p), args.repeat)
        print(f"{path.name}: {path.stat().st_size / 1e6:.1f} MB, {res.messages} messages")
        print(f"  scan_ms: {scan * 1e3:.1f}")
        print(f"  pyulog_ms: {ref * 1e3:.1f}")
        print(f"  scan_over_pyulog: {scan / ref:.2f}")


if __name__ == "__main__":
    main()
