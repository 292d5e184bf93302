"""Fuzz ``fwland replay`` with damaged ULogs under a memory and a time limit (issue 15).

Each input is one of the bundled real logs (tests/data/ulog) with a seeded mutation:

- ``bitflip``: one bit, at a position drawn from one section of the log: the file header, the
  definitions section, data-section message headers, data timestamps (the first field of every
  PX4 topic), msg_ids, other data payload, other data-section messages;
- ``multiflip``: 2 to 8 bits anywhere;
- ``byterun``: 1 to 4096 bytes overwritten (random, 0x00, 0xff or 0xab) at a section position;
- ``delete``: 1 to 64 bytes removed (the framing shifts);
- ``truncate``: the file cut at a random length (plus a few around the header and the
  definitions section);
- ``named``: the issue's two flips (fixed-wing log, byte 919630 bit 1 and byte 460074 bit 0).

Every case runs the real CLI (``fwland replay LOG -o DIR --no-plot``; ``--plot-every`` keeps
the plot for some) in a child forked from this process after fwland, pyulog and numpy are
imported, with ``RLIMIT_AS`` set to ``--mem-mb`` and killed after ``--timeout-s``. A case
passes if it exits 0, or exits 2 with exactly one line on stderr, with no traceback, within
the limits. Prints inputs tried per mutation kind, exit codes, tracebacks / multi-line errors /
timeouts found, the peak memory (the child's maximum RSS, which includes the ~100 MB of
imported modules it shares with this process) of the worst case and the slowest case, and
the failing cases (``--keep DIR`` keeps their files). Exit status 1 if any case failed.

Usage: ``python scripts/fuzz_ulog.py [--cases 3000] [--seed 15] [--jobs 2] [--json out.json]``
(``--cases`` counts the random cases; the two named ones are always added, ``--truncations N``
adds N cuts spread over the fixed-wing log).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import resource
import shutil
import signal
import sys
import tempfile
import time
import traceback
from collections import Counter
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # no threads in the process that forks
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np

REPO = Path(__file__).resolve().parents[1]
LOG_DIR = REPO / "tests" / "data" / "ulog"
FIXED_WING = "fw_f16_v1.11.3_takeoff.ulg"
#: Share of random cases on the fixed-wing log (the rest are spread over the others).
FIXED_WING_SHARE = 0.7
KINDS = ("bitflip", "multiflip", "byterun", "delete", "truncate")
KIND_WEIGHTS = (0.5, 0.1, 0.15, 0.1, 0.15)
SECTIONS = ("header", "definitions", "msg-header", "timestamp", "msg-id", "payload", "other")
NAMED = (
    {"log": FIXED_WING, "kind": "named", "section": "timestamp", "ops": [["flip", 919630, 1]]},
    {"log": FIXED_WING, "kind": "named", "section": "timestamp", "ops": [["flip", 460074, 0]]},
)
Case = dict[str, Any]


# --------------------------------------------------------------------------- mutations


def sections(data: bytes) -> dict[str, np.ndarray]:
    """Byte offsets of each section of a valid ULog (SECTIONS), by walking its messages."""
    pos, n = 16, len(data)
    out: dict[str, list[np.ndarray]] = {s: [] for s in SECTIONS}
    out["header"].append(np.arange(16))
    data_start = None
    while pos + 3 <= n:
        size, typ = data[pos] | (data[pos + 1] << 8), data[pos + 2]
        end = min(pos + 3 + size, n)
        if data_start is None and typ in b"ALC":
            data_start = pos
        if data_start is None:
            out["definitions"].append(np.arange(pos, end))
        else:
            out["msg-header"].append(np.arange(pos, pos + 3))
            if typ == ord("D") and size >= 10:
                out["msg-id"].append(np.arange(pos + 3, pos + 5))
                out["timestamp"].append(np.arange(pos + 5, pos + 13))
                out["payload"].append(np.arange(pos + 13, end))
            else:
                out["other"].append(np.arange(pos + 3, end))
        pos = end
    return {k: np.concatenate(v) if v else np.arange(0) for k, v in out.items()}


def make_cases(
    n: int, seed: int, logs: Mapping[str, bytes], *, named: bool = True, truncations: int = 0
) -> list[Case]:
    """``n`` seeded random cases over ``logs`` (name -> bytes), plus the named ones and
    ``truncations`` cuts of the fixed-wing log at lengths spread over the whole file (each
    replayed with ``--allow-truncated`` every other time)."""
    from fwland.core.seeding import rng

    names = sorted(logs)
    others = [x for x in names if x != FIXED_WING] or names
    secs = {name: sections(logs[name]) for name in names}
    cases: list[Case] = [dict(c) for c in NAMED if c["log"] in logs] if named else []
    for i in range(n):
        g = rng(seed, "fuzz_ulog", i)
        log = FIXED_WING if FIXED_WING in logs and g.random() < FIXED_WING_SHARE else None
        log = log or others[int(g.integers(len(others)))]
        size = len(logs[log])
        kind = KINDS[int(g.choice(len(KINDS), p=KIND_WEIGHTS))]
        live = [s for s in SECTIONS if secs[log][s].size]
        section = live[int(g.integers(len(live)))]
        at = int(g.choice(secs[log][section]))
        ops: list[list[Any]]
        if kind == "bitflip":
            ops = [["flip", at, int(g.integers(8))]]
        elif kind == "multiflip":
            k = int(g.integers(2, 9))
            ops = [["flip", int(g.integers(size)), int(g.integers(8))] for _ in range(k)]
            section = "anywhere"
        elif kind == "byterun":
            length = int(np.exp(g.uniform(0.0, np.log(4096.0))))
            fill = ("random", 0x00, 0xFF, 0xAB)[int(g.integers(4))]
            seed_run = int(g.integers(2**31))
            ops = [["run", at, length, fill if fill == "random" else int(fill), seed_run]]
        elif kind == "delete":
            ops = [["delete", at, int(g.integers(1, 65))]]
        else:
            if g.random() < 0.1:
                at = int(g.integers(0, 64)) if g.random() < 0.5 else int(g.integers(16, 30000))
            else:
                at = int(g.integers(size))
            ops = [["truncate", at]]
            section = "length"
        args = ["--allow-truncated"] if kind == "truncate" and g.random() < 0.5 else []
        cases.append({"log": log, "kind": kind, "section": section, "ops": ops, "args": args})
    log = FIXED_WING if FIXED_WING in logs else names[0]
    g = rng(seed, "fuzz_ulog", "truncations")
    edges = np.linspace(0, len(logs[log]), truncations + 1)
    for i in range(truncations):
        at = int(g.integers(int(edges[i]), int(edges[i + 1])))
        args = ["--allow-truncated"] if i % 2 else []
        cases.append(
            {
                "log": log,
                "kind": "truncate",
                "section": "spread",
                "ops": [["truncate", at]],
                "args": args,
            }
        )
    return cases


def mutate(data: bytes, ops: Sequence[Sequence[Any]]) -> bytes:
    """Apply a case's operations to a log's bytes."""
    b = bytearray(data)
    for op in ops:
        if op[0] == "flip":
            b[op[1]] ^= 1 << op[2]
        elif op[0] == "run":
            at, length, fill, seed = op[1], op[2], op[3], op[4]
            length = min(length, len(b) - at)
            if fill == "random":
                chunk = np.random.default_rng(seed).integers(0, 256, length, dtype=np.uint8)
                b[at : at + length] = chunk.tobytes()
            else:
                b[at : at + length] = bytes([fill]) * length
        elif op[0] == "delete":
            del b[op[1] : op[1] + op[2]]
        elif op[0] == "truncate":
            del b[op[1] :]
        else:
            raise ValueError(f"unknown operation {op!r}")
    return bytes(b)


def label(case: Case) -> str:
    ops = ";".join(":".join(str(x) for x in op[:3]) for op in case["ops"])
    args = "".join(f" {a}" for a in case.get("args", ()))
    return f"{case['kind']} {case['log']} {case['section']} {ops}{args}"


# --------------------------------------------------------------------------- running


def _child(case: Case, data: bytes, work: Path, mem_bytes: int, plot: bool) -> None:
    """In the forked child: write the mutated log, limit memory, run the CLI, exit."""
    code = 1
    try:
        log = work / "case.ulg"
        log.write_bytes(mutate(data, case["ops"]))
        err = os.open(work / "stderr", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        os.dup2(err, 2)
        os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
        resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
        from fwland.cli import main

        sys.argv = ["fwland", "replay", str(log), "-o", str(work / "out")]
        sys.argv += [*case.get("args", ()), *([] if plot else ["--no-plot"])]
        main()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else int(exc.code is not None)
    except BaseException:
        traceback.print_exc()
        code = 1
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(BaseException):  # the child must reach os._exit
                stream.flush()
        os._exit(code)


def run_cases(
    cases: Sequence[Case],
    logs: Mapping[str, bytes],
    *,
    mem_mb: float = 1500.0,
    timeout_s: float = 60.0,
    jobs: int = 1,
    plot_every: int = 0,
    keep: Path | None = None,
) -> list[dict[str, Any]]:
    """Run every case in a forked child (module docstring); one result dict per case."""
    import fwland.cli  # imported once, shared by every child
    import fwland.logs.replay

    with contextlib.suppress(ModuleNotFoundError):
        import pyulog  # noqa: F401
    print(f"fwland from {Path(fwland.cli.__file__).parents[1]}", file=sys.stderr)
    mem_bytes = int(mem_mb * 1e6)
    root = Path(tempfile.mkdtemp(prefix="fuzz_ulog_"))
    results: list[dict[str, Any]] = [{} for _ in cases]
    running: dict[int, tuple[int, Path, float]] = {}
    todo = iter(enumerate(cases))
    try:
        while True:
            while len(running) < max(1, jobs):
                nxt = next(todo, None)
                if nxt is None:
                    break
                i, case = nxt
                work = root / str(i)
                work.mkdir()
                plot = bool(plot_every) and i % plot_every == 0
                pid = os.fork()
                if pid == 0:
                    _child(case, logs[case["log"]], work, mem_bytes, plot)
                running[pid] = (i, work, time.perf_counter())
            if not running:
                break
            time.sleep(0.005)
            for pid, (i, work, t0) in list(running.items()):
                done, status, usage = os.wait4(pid, os.WNOHANG)
                wall = time.perf_counter() - t0
                if done == 0 and wall < timeout_s:
                    continue
                if done == 0:
                    os.kill(pid, signal.SIGKILL)
                    _, status, usage = os.wait4(pid, 0)
                del running[pid]
                results[i] = _result(cases[i], work, status, usage, wall, done == 0, keep, logs)
                shutil.rmtree(work, ignore_errors=True)
    finally:
        for pid in running:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        shutil.rmtree(root, ignore_errors=True)
    return results


def _result(
    case: Case,
    work: Path,
    status: int,
    usage: Any,
    wall: float,
    timed_out: bool,
    keep: Path | None,
    logs: Mapping[str, bytes],
) -> dict[str, Any]:
    err_file = work / "stderr"
    err = err_file.read_text(errors="replace") if err_file.exists() else ""
    rc = os.waitstatus_to_exitcode(status)
    lines = err.strip().splitlines()
    res = {
        "case": label(case),
        "kind": case["kind"],
        "rc": rc,
        "wall_s": round(wall, 3),
        "peak_rss_mb": round(usage.ru_maxrss / 1024.0, 1),  # Linux: KiB
        "timed_out": timed_out,
        "traceback": "Traceback (most recent call last)" in err,
        "stderr_lines": len(lines),
        "stderr": lines[-1][:300] if lines else "",
    }
    res["ok"] = bool(
        not timed_out
        and not res["traceback"]
        and (rc == 0 or (rc == 2 and len(lines) == 1 and lines[0].startswith("fwland: error: ")))
    )
    if not res["ok"] and keep is not None:
        keep.mkdir(parents=True, exist_ok=True)
        name = label(case).replace(" ", "_").replace(";", "+").replace(":", "-")
        (keep / f"{name}.ulg").write_bytes(mutate(logs[case["log"]], case["ops"]))
        (keep / f"{name}.stderr").write_text(err)
    return res


# --------------------------------------------------------------------------- report


def summary(results: Sequence[Mapping[str, Any]]) -> Iterator[str]:
    """Lines of the campaign report."""
    kinds = Counter(r["kind"] for r in results)
    yield f"inputs tried: {len(results)} (" + ", ".join(f"{k} {v}" for k, v in kinds.items()) + ")"
    for k in kinds:
        rs = [r for r in results if r["kind"] == k]
        codes = Counter(r["rc"] for r in rs)
        yield (
            f"  {k:9s} exit codes "
            + ", ".join(f"{c}: {v}" for c, v in sorted(codes.items()))
            + f"; failed {sum(not r['ok'] for r in rs)}"
        )
    yield f"tracebacks: {sum(r['traceback'] for r in results)}"
    multi = sum(r["rc"] == 2 and r["stderr_lines"] != 1 for r in results)
    yield f"exit 2 with more than one stderr line: {multi}"
    yield f"other exit codes: {sum(r['rc'] not in (0, 2) for r in results)}"
    yield f"timeouts: {sum(r['timed_out'] for r in results)}"
    worst = max(results, key=lambda r: r["peak_rss_mb"])
    yield (
        f"peak memory, worst case: {worst['peak_rss_mb']:.0f} MB RSS ({worst['case']}, "
        f"exit {worst['rc']})"
    )
    slow = max(results, key=lambda r: r["wall_s"])
    yield f"slowest case: {slow['wall_s']:.2f} s ({slow['case']}, exit {slow['rc']})"
    reasons = Counter(_reason(r["stderr"]) for r in results if r["rc"] == 2)
    yield "exit-2 reasons: " + "; ".join(f"{k} {v}" for k, v in reasons.most_common(12))
    failed = [r for r in results if not r["ok"]]
    yield f"failed: {len(failed)}"
    for r in failed[:30]:
        yield (
            f"  FAIL {r['case']}: rc {r['rc']}, {r['wall_s']} s, {r['peak_rss_mb']} MB: "
            f"{r['stderr']}"
        )


def _reason(line: str) -> str:
    """The kind of an error line, without file names and numbers."""
    text = line.split(": ", 2)[-1]
    for key in (
        "corrupt at byte",
        "truncated",
        "cannot parse",
        "pyulog found invalid",
        "vehicle",
        "no vehicle_local_position",
        "no acceleration",
        "no gyro",
        "no logged data",
        "memory",
        "not a PX4 ULog",
        "no time span",
    ):
        if key in text:
            return key
    return text[:50]


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=3000, help="random cases (plus the named two)")
    ap.add_argument("--seed", type=int, default=15)
    ap.add_argument("--truncations", type=int, default=0, help="cuts spread over the file")
    ap.add_argument("--logs", nargs="*", default=None, help="log names in tests/data/ulog")
    ap.add_argument("--mem-mb", type=float, default=1500.0, help="RLIMIT_AS of each case")
    ap.add_argument("--timeout-s", type=float, default=60.0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--plot-every", type=int, default=0, help="keep the plot in every Nth case")
    ap.add_argument("--json", type=Path, default=None, help="write every result here")
    ap.add_argument("--keep", type=Path, default=None, help="keep failing inputs here")
    args = ap.parse_args(argv)
    names = args.logs or sorted(p.name for p in LOG_DIR.glob("*.ulg"))
    logs = {name: (LOG_DIR / name).read_bytes() for name in names}
    cases = make_cases(args.cases, args.seed, logs, truncations=args.truncations)
    t0 = time.perf_counter()
    results = run_cases(
        cases, logs, mem_mb=args.mem_mb, timeout_s=args.timeout_s, jobs=args.jobs,
        plot_every=args.plot_every, keep=args.keep,
    )  # fmt: skip
    print(f"seed {args.seed}, RLIMIT_AS {args.mem_mb:g} MB, timeout {args.timeout_s:g} s, "
          f"{args.jobs} jobs, {time.perf_counter() - t0:.0f} s")  # fmt: skip
    for line in summary(results):
        print(line)
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=1) + "\n")
    return 0 if all(r["ok"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
