"""Run store: append-only, torn last line ignored, refuses to overwrite or mix sweeps."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from fwland.core.errors import FwlandError, InputFileError
from fwland.study.runstore import (
    RECORDS_NAME,
    RunStore,
    fingerprint,
    settings_differences,
    store_path,
)

SETTINGS = {
    "airframes": ["zagi", "x8"],
    "scenarios": ["approach"],
    "runs": 20,
    "grid": {"LNDFW_AIRSPD_MAX": [6.0, 8.0], "LNDFW_VELI_MAX": [4.0, 5.0]},
    "seed": 1,
}


def test_records_round_trip_exactly(tmp_path: Path) -> None:
    record = {
        "delay_s": 0.1 + 0.2,
        "nan": float("nan"),
        "inf": math.inf,
        "n": np.int64(3),
        "f": np.float32(0.1),
        "ok": np.bool_(True),
        "arr": np.arange(3),
        "reason": 'diverged: NaN in "u"\n',
    }
    with RunStore.open(tmp_path, SETTINGS, resume=False) as store:
        store.append("zagi/approach/0", record)
        store.append("x8/approach/0", {"a": 1})
        assert store.completed_keys == {"zagi/approach/0", "x8/approach/0"}
        (key, got), _ = list(store.records())
    assert key == "zagi/approach/0"
    assert got["delay_s"] == 0.1 + 0.2 and math.isnan(got["nan"]) and got["inf"] == math.inf
    assert got["n"] == 3 and got["f"] == float(np.float32(0.1)) and got["ok"] is True
    assert got["arr"] == [0, 1, 2] and got["reason"] == record["reason"]


def test_sorted_records(tmp_path: Path) -> None:
    with RunStore.open(tmp_path, SETTINGS, resume=False) as store:
        for k in ("b", "c", "a"):
            store.append(k, {"k": k})
        assert [k for k, _ in store.sorted_records()] == ["a", "b", "c"]
        assert [r["k"] for _, r in store.sorted_records(lambda k: -ord(k))] == ["c", "b", "a"]
        with pytest.raises(ValueError, match="'a' is already in the run store"):
            store.append("a", {})


def test_a_torn_last_line_is_ignored_and_cut_on_resume(tmp_path: Path) -> None:
    with RunStore.open(tmp_path, SETTINGS, resume=False) as store:
        store.append("r0", {"x": 0})
        store.append("r1", {"x": 1})
    records = store_path(tmp_path) / RECORDS_NAME
    with open(records, "ab") as f:
        f.write(b'{"key":"r2","record":{"x"')  # killed mid-write
    with RunStore.open(tmp_path, SETTINGS, resume=True) as store:
        assert store.completed_keys == {"r0", "r1"}
        store.append("r2", {"x": 2})
        assert [r["x"] for _, r in store.records()] == [0, 1, 2]
    assert all(json.loads(line) for line in records.read_text().splitlines())


def test_corruption_in_the_middle_is_an_error(tmp_path: Path) -> None:
    with RunStore.open(tmp_path, SETTINGS, resume=False) as store:
        store.append("r0", {"x": 0})
    records = store_path(tmp_path) / RECORDS_NAME
    records.write_bytes(b"garbage\n" + records.read_bytes())
    with pytest.raises(InputFileError, match=r"run store damaged: .*runs.jsonl line 1: not JSON"):
        RunStore.open(tmp_path, SETTINGS, resume=True)


def test_a_new_sweep_refuses_to_overwrite_an_interrupted_one(tmp_path: Path) -> None:
    with RunStore.open(tmp_path, SETTINGS, resume=False) as store:
        store.append("r0", {"x": 0})
    with pytest.raises(
        FwlandError, match=r"holds an interrupted sweep \(1 runs done, started .*--resume.*-o"
    ):
        RunStore.open(tmp_path, SETTINGS, resume=False)


def test_an_interrupted_sweep_with_no_runs_stored_may_be_overwritten(tmp_path: Path) -> None:
    RunStore.open(tmp_path, SETTINGS, resume=False).close()  # e.g. failed before any run ended
    with RunStore.open(tmp_path, {**SETTINGS, "runs": 5}, resume=False) as store:
        assert len(store) == 0


def test_a_finished_sweep_may_be_overwritten(tmp_path: Path) -> None:
    with RunStore.open(tmp_path, SETTINGS, resume=False) as store:
        store.append("r0", {"x": 0})
        store.mark_complete()
    with RunStore.open(tmp_path, {**SETTINGS, "runs": 5}, resume=False) as store:
        assert len(store) == 0 and not store.is_complete


def test_resume_refuses_different_settings_naming_them(tmp_path: Path) -> None:
    RunStore.open(tmp_path, SETTINGS, resume=False).close()
    changed = {**SETTINGS, "runs": 50, "grid": {**SETTINGS["grid"], "LNDFW_VELI_MAX": [4.0]}}
    with pytest.raises(
        FwlandError,
        match=r"settings differ from the interrupted sweep in .*: "
        r"grid.LNDFW_VELI_MAX: was \[4.0, 5.0\], now \[4.0\]; runs: was 20, now 50\. "
        r"Rerun the original command with --resume",
    ):
        RunStore.open(tmp_path, changed, resume=True)


def test_resume_with_nothing_to_resume(tmp_path: Path) -> None:
    with pytest.raises(FwlandError, match="--resume: there is no interrupted sweep in"):
        RunStore.open(tmp_path / "new", SETTINGS, resume=True)
    assert not (tmp_path / "new").exists()  # nothing created


def test_fingerprint_ignores_key_order_and_tuple_vs_list() -> None:
    reordered = dict(reversed(list(SETTINGS.items())))
    assert fingerprint(reordered) == fingerprint({**SETTINGS, "airframes": ("zagi", "x8")})
    assert fingerprint(SETTINGS) != fingerprint({**SETTINGS, "seed": 2})
    assert settings_differences(SETTINGS, {**SETTINGS, "extra": 1}) == [
        "extra: was (not set), now 1"
    ]


def test_one_sweep_per_directory_at_a_time(tmp_path: Path) -> None:
    with (
        RunStore.open(tmp_path, SETTINGS, resume=False),
        pytest.raises(FwlandError, match="another fwland sweep is writing to"),
    ):
        RunStore.open(tmp_path, SETTINGS, resume=True)


KILL_SCRIPT = textwrap.dedent(
    """
    import os, signal, sys
    from fwland.study.runstore import RunStore
    store = RunStore.open(sys.argv[1], {{"runs": 1000}}, resume={resume})
    for i in range(1000):
        if str(i) in store:
            continue
        store.append(str(i), {{"i": i, "pad": "x" * 500}})
        if i == {kill_at}:
            os.kill(os.getpid(), signal.SIGKILL)
    store.mark_complete()
    """
)


def test_sigkill_then_resume_loses_nothing(tmp_path: Path) -> None:
    for resume, kill_at in ((False, 300), (True, 700), (True, -1)):
        script = KILL_SCRIPT.format(resume=resume, kill_at=kill_at)
        proc = subprocess.run([sys.executable, "-c", script, str(tmp_path)], check=False)
        assert proc.returncode == (-9 if kill_at >= 0 else 0)
    with RunStore.open(tmp_path, {"runs": 1000}, resume=True) as store:
        assert [r["i"] for _, r in store.sorted_records(int)] == list(range(1000))
    assert os.path.getsize(store_path(tmp_path) / RECORDS_NAME) > 500_000
