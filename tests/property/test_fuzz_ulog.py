"""Fuzz ``fwland replay`` with damaged real logs under memory and time limits (issue 15).

A damaged ULog must give exit 0 or exit 2 with one line on stderr, never a traceback, within
1.5 GB of address space and 60 s. Most cases run through scripts/fuzz_ulog.py (seeded bit
flips in every section of the bundled logs, including the issue's two, byte runs, deletions
and truncations at lengths spread over the file; each case the real CLI in a forked child with
RLIMIT_AS); a few run as separate ``python -m fwland`` processes. The big campaign is the same
script with ``--cases 3000``.
"""

from __future__ import annotations

import json
import resource
import struct
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "scripts" / "fuzz_ulog.py"
FW = REPO / "tests" / "data" / "ulog" / "fw_f16_v1.11.3_takeoff.ulg"
MEM_BYTES = 1_500_000_000
TIMEOUT_S = 60.0
pytestmark = [
    pytest.mark.skipif(sys.platform != "linux", reason="fork, RLIMIT_AS and ru_maxrss in KiB"),
]


def test_seeded_mutations_of_the_bundled_logs_fail_cleanly(tmp_path: Path) -> None:
    pytest.importorskip("pyulog")
    out = tmp_path / "results.json"
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--cases", "34", "--truncations", "10", "--seed", "15",
         "--mem-mb", str(MEM_BYTES / 1e6), "--timeout-s", str(TIMEOUT_S), "--json", str(out)],
        capture_output=True, text=True, timeout=600, check=False,
    )  # fmt: skip
    assert out.exists(), proc.stderr
    results = json.loads(out.read_text())
    failed = [r for r in results if not r["ok"]]
    assert not failed, "\n".join(f"{r['case']}: rc {r['rc']}: {r['stderr']}" for r in failed)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert len(results) == 46
    for r in results:
        assert r["rc"] in (0, 2) and not r["traceback"] and not r["timed_out"], r
        assert r["rc"] == 0 or r["stderr_lines"] == 1, r
        assert r["peak_rss_mb"] * 1.024e6 < MEM_BYTES and r["wall_s"] < TIMEOUT_S, r
    named = [r for r in results if r["kind"] == "named"]
    assert [r["rc"] for r in named] == [2, 2]
    assert all("corrupt at byte" in r["stderr"] and "sensor_combined" in r["stderr"] for r in named)
    kinds = Counter(r["kind"] for r in results)
    assert {"bitflip", "byterun", "truncate", "named"} <= set(kinds), kinds
    assert sum("mc_quad" in r["case"] for r in results) >= 5
    codes = Counter(r["rc"] for r in results)
    assert codes[0] >= 5 and codes[2] >= 20, codes  # both outcomes are exercised
    assert any("--allow-truncated" in r["case"] and r["rc"] == 0 for r in results)


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEM_BYTES, MEM_BYTES))


def _replay(log: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fwland", "replay", str(log), "-o", str(log.parent / "out"),
         "--no-plot", *args],
        capture_output=True, text=True, timeout=TIMEOUT_S, preexec_fn=_limit_memory, check=False,
        cwd=log.parent,
    )  # fmt: skip


def _one_line_exit_2(proc: subprocess.CompletedProcess[str], *words: str) -> None:
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert lines[0].startswith("fwland: error: ") and all(w in lines[0] for w in words), lines


def test_cli_process_refuses_the_issues_flip_in_bounded_memory(tmp_path: Path) -> None:
    pytest.importorskip("pyulog")
    raw = bytearray(FW.read_bytes())
    raw[919630] ^= 1 << 1  # asked numpy for 105 TiB before the scan
    bad = tmp_path / "flip.ulg"
    bad.write_bytes(bytes(raw))
    _one_line_exit_2(_replay(bad), "corrupt at byte 919618", "4.57e+03 years")
    assert not (tmp_path / "out").exists()


def test_cli_process_refuses_a_format_pyulog_would_expand_forever(tmp_path: Path) -> None:
    pytest.importorskip("pyulog")

    def msg(kind: str, payload: bytes) -> bytes:
        return struct.pack("<HB", len(payload), ord(kind)) + payload

    raw = b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 10**8) + msg("B", bytes(40))
    raw += msg("F", b"t:uint64_t timestamp;u[65535] x;") + msg("F", b"u:uint8_t[65535] y;")
    raw += msg("A", b"\x00\x00\x00t")
    bad = tmp_path / "nested.ulg"
    bad.write_bytes(raw)
    _one_line_exit_2(_replay(bad), "flatten to more than 1048576 fields")


def test_cli_process_replays_a_cut_log_only_when_allowed(tmp_path: Path) -> None:
    pytest.importorskip("pyulog")
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(FW.read_bytes()[:1_000_003])
    _one_line_exit_2(_replay(cut), "truncated", "--allow-truncated")
    proc = _replay(cut, "--allow-truncated")
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert "truncated" in proc.stdout and "replayed the readable part" in proc.stdout
