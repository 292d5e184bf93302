"""Worker processes of a sweep (issue 15 findings 9, 16, 17): a dying worker gives the same
report under every executor, a killed sweep's workers exit at once and quietly, and ``--jobs 1``
survives a crashing flight too. Faults come from ``FWLAND_TEST_FAULT``
(:mod:`fwland.study.faults`); the sweeps run in subprocesses where the main process is killed
or its worker crashes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import psutil
import pytest

from fwland.study.faults import FAULT_ENV, FAULT_SLEEP_ENV
from fwland.study.plan import SweepConfig
from fwland.study.sweep import run_sweep

SWEEP = [sys.executable, "-m", "fwland", "sweep", "--airframe", "zagi", "--scenario", "approach",
         "--grid", "LNDFW_AIRSPD_MAX=6,8", "--quiet"]  # fmt: skip


def test_a_dying_flight_gives_the_same_report_under_dask_and_the_pool(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("distributed")
    monkeypatch.setenv(FAULT_ENV, "exit@zagi/approach/*")  # every attempt's worker dies
    config = SweepConfig(
        airframes=("zagi",), scenarios=("approach",), runs=1,
        grid={"LNDFW_AIRSPD_MAX": (6.0, 8.0)}, jobs=2,
    )  # fmt: skip
    local = run_sweep(replace(config, output_dir=str(tmp_path / "local")))
    dask = run_sweep(replace(config, output_dir=str(tmp_path / "dask"), executor="dask"))
    assert local.failures == dask.failures == {"zagi/worker_died": 1}
    a = (tmp_path / "local" / "zagi_runs.csv").read_bytes()
    b = (tmp_path / "dask" / "zagi_runs.csv").read_bytes()
    assert a == b
    assert b"worker_died: the worker process died running it, on each of 2 attempts" in a


def _busy_sweep(tmp_path: Path) -> tuple[subprocess.Popen[str], list[psutil.Process]]:
    """A --jobs 2 sweep whose two workers are each busy with a flight (sleeping 20 s first)."""
    env = {**os.environ, FAULT_ENV: "sleep@*", FAULT_SLEEP_ENV: "20"}
    cmd = [*SWEEP, "--runs", "2", "--jobs", "2", "-o", str(tmp_path / "reports")]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    workers: list[psutil.Process] = []
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.1)
        children = psutil.Process(proc.pid).children()  # workers, and the resource tracker
        workers = [p for p in children if "spawn_main" in " ".join(p.cmdline())]
    assert len(workers) == 2, "the workers did not start"
    time.sleep(1.0)  # they have imported fwland and picked up a flight
    return proc, workers


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_killing_the_sweep_stops_its_workers_quietly(tmp_path: Path, sig: signal.Signals) -> None:
    proc, workers = _busy_sweep(tmp_path)
    t0 = time.monotonic()
    os.kill(proc.pid, sig)  # the main process only, not its process group
    _gone, alive = psutil.wait_procs(workers, timeout=10)
    took = time.monotonic() - t0
    for p in alive:
        p.kill()
    assert not alive, f"workers still running {took:.1f} s after the sweep was killed"
    assert took < 5.0  # not after their 20 s flight
    _out, err = proc.communicate(timeout=30)
    assert "Traceback" not in err and "BrokenPipeError" not in err, err
    if sig == signal.SIGTERM:
        assert proc.returncode == 143 and "--resume" in err
    else:
        assert proc.returncode == -signal.SIGKILL


@pytest.mark.jsbsim
def test_jobs_1_survives_a_crashing_flight(tmp_path: Path) -> None:
    """The README: a dying worker is replaced and its flight retried, for every --jobs."""
    out = tmp_path / "reports"
    env = {**os.environ, FAULT_ENV: "exit@zagi/approach/0"}
    proc = subprocess.run(
        [*SWEEP[:-1], "--runs", "2", "--jobs", "1", "-o", str(out)],
        capture_output=True, text=True, timeout=300, env=env,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "2 flights, 1 failed" in proc.stdout
    rows = (out / "zagi_runs.csv").read_text().splitlines()
    assert any(",0,kalman," in r and "worker_died: the worker process died" in r for r in rows)
    assert (out / "zagi_recommended_px4_airspeed.params").exists()  # from the flight that flew
