"""What a sweep checks before it flies (issue 15 findings 4, 5, 6, 7, 10, 12, 13, 14).

No flight is flown here: every run is failed on purpose by ``FWLAND_TEST_FAULT=raise@*``
(:mod:`fwland.study.faults`, inherited by the worker processes), so a sweep takes about a
second, the time to start one worker process.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from fwland.cli import cli
from fwland.core.errors import FwlandError
from fwland.metrics.definitions import POINT_METRICS, RUN_FLAGS
from fwland.sim.airframes import AIRCRAFT_DIR_ENV
from fwland.study import dask_pool
from fwland.study.faults import FAULT_ENV
from fwland.study.plan import SweepConfig, plan_sweep
from fwland.study.process_pool import ProcessExecutor
from fwland.study.report import recommended_params_name
from fwland.study.runstore import COMPLETE_NAME, MANIFEST_NAME, RECORDS_NAME, store_path
from fwland.study.sweep import run_sweep
from tests.helpers import REPO, square

CONFIG = SweepConfig(
    airframes=("zagi",),
    scenarios=("approach",),
    runs=2,
    grid={"LNDFW_AIRSPD_MAX": (6.0, 8.0)},
    airspeed_path="kalman",  # one path: the run-store tests edit its metrics
    jobs=1,
)


@pytest.fixture
def failing(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(FAULT_ENV, "raise@*")


def cli_sweep(*args: str, env: dict[str, str] | None = None) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, ["sweep", *args], env=env)
    return result.exit_code, result.stdout, result.stderr


# --- finding 4: no recommendation from nothing ----------------------------------------------


def test_no_recommendation_when_every_flight_failed(failing: None, tmp_path: Path) -> None:
    out = tmp_path / "reports"
    result = run_sweep(replace(CONFIG, output_dir=str(out)))
    assert result.n_failed == 2
    assert result.unrecommended == (
        "no recommendation for zagi: none of its 2 flights succeeded (2 exception); "
        "see failure_reason in zagi_runs.csv",
    )
    assert not list(out.glob("zagi_recommended*.params"))
    meta = json.loads((out / "zagi.json").read_text())
    (rec,) = meta["recommendation"]
    assert rec["recommended"] is None and rec["qualified"] is False
    assert rec["rule"].startswith("no recommendation for zagi")
    assert meta["recommended_params_files"] == {}
    assert all((out / name).is_file() for name in meta["files"])  # claims only what exists
    assert not [name for name in meta["files"] if name.endswith(".params")]
    assert not list(out.glob("*.png")) and meta["heatmaps"] != "written"


def test_the_cli_says_why_and_exits_1(failing: None, tmp_path: Path) -> None:
    out = tmp_path / "reports"
    args = ["--airframe", "zagi", "--scenario", "approach", "--runs", "2", "--jobs", "1"]
    code, stdout, stderr = cli_sweep(*args, "-o", str(out))
    assert code == 1, (stdout, stderr)
    assert "2 flights, 2 failed" in stdout and "recommended" not in stdout
    assert stderr == (
        "fwland: error: no recommendation for zagi: none of its 2 flights succeeded "
        "(2 exception); see failure_reason in zagi_runs.csv\n"
    )
    code, stdout, stderr = cli_sweep(*args, "--quiet", "-o", str(tmp_path / "q"))
    assert code == 1 and stdout == "" and "no recommendation for zagi" in stderr


def test_an_old_recommendation_is_removed(failing: None, tmp_path: Path) -> None:
    out = tmp_path / "reports"
    out.mkdir()
    old = [out / recommended_params_name("zagi", "kalman")]
    for path in old:
        path.write_text("1\t1\tLNDFW_AIRSPD_MAX\t6\t9\n")
    run_sweep(replace(CONFIG, output_dir=str(out)))
    assert not any(path.exists() for path in old)


# --- finding 5: the aircraft directory is checked up front ----------------------------------


def broken_models(tmp_path: Path) -> Iterator[tuple[str, Path, str]]:
    """(what, FWLAND_AIRCRAFT_DIR, message) for each kind of broken model."""
    yield "missing", tmp_path / "nonexistent", "is not a directory"
    (tmp_path / "empty").mkdir(parents=True)
    yield "empty", tmp_path / "empty", r"empty/zagi/zagi\.xml: no such file"
    cases = {
        "truncated": lambda p: p.write_bytes(p.read_bytes()[:3000]),
        "malformed": lambda p: p.write_text("this is not XML"),
        "empty file": lambda p: p.write_text(""),
        "not jsbsim": lambda p: p.write_text("<html></html>"),
        "no engine": lambda p: (p.parent / "engine" / "zagi_motor.xml").unlink(),
        "bad engine": lambda p: (p.parent / "engine" / "zagi_prop.xml").write_text("<a>"),
    }
    messages = {
        "truncated": r"zagi\.xml: not well-formed XML at line \d+",
        "malformed": r"zagi\.xml: not well-formed XML at line 1",
        "empty file": r"zagi\.xml: the file is empty",
        "not jsbsim": r"not a JSBSim model \(root element <html>",
        "no engine": r"its engine file 'zagi_motor' is missing",
        "bad engine": r"thruster file of zagi .*zagi_prop\.xml: not well-formed XML",
    }
    for what, damage in cases.items():
        root = tmp_path / what.replace(" ", "_")
        shutil.copytree(REPO / "aircraft", root)
        damage(root / "zagi" / "zagi.xml")
        yield what, root, messages[what]


def test_a_broken_model_is_found_before_any_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import re

    for what, root, message in broken_models(tmp_path / "models"):
        monkeypatch.setenv(AIRCRAFT_DIR_ENV, str(root))
        out = tmp_path / f"out_{what}"
        with pytest.raises(FwlandError) as info:
            run_sweep(replace(CONFIG, output_dir=str(out)))
        assert re.search(message, str(info.value)), (what, str(info.value))
        assert "\n" not in str(info.value) and not out.exists(), what
        result = CliRunner().invoke(
            cli, ["fly", "--airframe", "zagi", "--scenario", "approach", "-o", str(out)]
        )
        assert result.exit_code == 2, (what, result.output)
        assert result.stderr.count("\n") == 1 and re.search(message, result.stderr), what
        assert not out.exists(), what


# --- finding 6: the run store's fingerprint includes the model ------------------------------


def test_resume_refuses_a_changed_model(
    failing: None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    models = tmp_path / "aircraft"
    shutil.copytree(REPO / "aircraft", models)
    monkeypatch.setenv(AIRCRAFT_DIR_ENV, str(models))
    out = tmp_path / "reports"
    config = replace(CONFIG, output_dir=str(out))
    run_sweep(config)
    (store_path(out) / COMPLETE_NAME).unlink()  # as if it had been interrupted
    xml = models / "zagi" / "zagi.xml"
    original = xml.read_text()
    xml.write_text(
        original.replace(
            '<emptywt unit="KG"> 1.56 </emptywt>', '<emptywt unit="KG"> 5.5 </emptywt>'
        )
    )
    assert xml.read_text() != original
    with pytest.raises(FwlandError, match=r"settings differ .*input_files\.aircraft/zagi: was"):
        run_sweep(replace(config, resume=True))
    engine = models / "zagi" / "engine" / "zagi_prop.xml"  # any file of the model counts
    xml.write_text(original)
    engine.write_text(engine.read_text() + "\n<!-- changed -->\n")
    with pytest.raises(FwlandError, match=r"input_files\.aircraft/zagi"):
        run_sweep(replace(config, resume=True))
    engine.write_text(engine.read_text().replace("\n<!-- changed -->\n", ""))
    assert run_sweep(replace(config, resume=True)).n_runs == 2
    settings = plan_sweep(config).settings()
    assert set(settings["input_files"]) == {"aircraft/zagi"} and settings["jsbsim_version"]


# --- finding 7: only fwland's own temporaries are deleted -----------------------------------


def test_the_sweep_keeps_the_user_s_dot_files(failing: None, tmp_path: Path) -> None:
    out = tmp_path / "reports"
    out.mkdir()
    for name in (".env.tmpl", ".notes.tmp", ".zagi.csv.abc123.tmp"):
        (out / name).write_text("mine")
    (out / ".zagi.csv.abcd1234.fwland-tmp").write_text("left by a killed writer")
    run_sweep(replace(CONFIG, output_dir=str(out)))
    assert all((out / n).read_text() == "mine" for n in (".env.tmpl", ".notes.tmp"))
    assert (out / ".zagi.csv.abc123.tmp").exists()
    assert not (out / ".zagi.csv.abcd1234.fwland-tmp").exists()


# --- finding 10: the scheduler is checked before anything is created ------------------------


def test_an_unreachable_scheduler_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("distributed")
    monkeypatch.setattr(dask_pool, "CONNECT_TIMEOUT_S", 1.0)
    out = tmp_path / "reports"
    config = replace(CONFIG, output_dir=str(out), executor="dask", scheduler="tcp://127.0.0.1:1")
    with pytest.raises(FwlandError, match="cannot connect to a dask scheduler"):
        run_sweep(config)
    assert not out.exists()


# --- finding 12: a damaged run store -------------------------------------------------------


def _ok_record(n_points: int, paths: tuple[str, ...] = ("kalman",)) -> dict[str, Any]:
    metrics = {p: {m: [0.0] * n_points for m in POINT_METRICS} for p in paths}
    flags = dict.fromkeys(RUN_FLAGS, False)
    return {"status": "ok", "failure_reason": "", "draw": {}, "flags": flags, "metrics": metrics}


def _line(key: str, record: Any) -> bytes:
    return (json.dumps({"key": key, "record": record}) + "\n").encode()


TEXT_METRICS = {**_ok_record(2), "metrics": {"kalman": {m: ["x"] * 2 for m in POINT_METRICS}}}
RUN1 = "zagi/approach/1"
DAMAGE: list[tuple[str, Any, str]] = [
    ("foreign key", _line("x8/approach/0", {"status": "failed"}), "is not a run of this sweep"),
    ("empty record", _line(RUN1, {}), "status None is neither"),
    ("short arrays", _line(RUN1, _ok_record(1)), "is not a list of 2 numbers"),
    ("missing path", _line(RUN1, _ok_record(2, ("px4",))), "no metrics for the kalman"),
    ("text metric", _line(RUN1, TEXT_METRICS), "not a number"),
    ("not a record", b"[1, 2, 3]\n", "not a run record"),
    ("key not text", b'{"key": 7, "record": {}}\n', "the key must be text"),
    ("not json", b"{oops\n", "not JSON"),
    ("duplicate", None, "appears twice"),
]


@pytest.fixture
def interrupted(failing: None, tmp_path: Path) -> Path:
    """A store of a finished 2-run sweep, marked unfinished: --resume would read it."""
    out = tmp_path / "reports"
    run_sweep(replace(CONFIG, output_dir=str(out)))
    (store_path(out) / COMPLETE_NAME).unlink()
    lines = (store_path(out) / RECORDS_NAME).read_bytes().splitlines(keepends=True)
    (store_path(out) / RECORDS_NAME).write_bytes(lines[0])  # one run to do
    for p in out.glob("zagi*"):
        p.unlink()
    return out


@pytest.mark.parametrize(("what", "line", "message"), DAMAGE, ids=[d[0] for d in DAMAGE])
def test_a_damaged_store_is_refused_before_any_flight(
    interrupted: Path, what: str, line: bytes | None, message: str
) -> None:
    records = store_path(interrupted) / RECORDS_NAME
    first = records.read_bytes()
    records.write_bytes(first + (first if line is None else line))
    before = records.read_bytes()
    with pytest.raises(FwlandError) as info:
        run_sweep(replace(CONFIG, output_dir=str(interrupted), resume=True))
    text = str(info.value)
    assert text.startswith("run store damaged: ") and message in text, text
    assert "line 2" in text and "delete" in text
    assert records.read_bytes() == before  # nothing flown, nothing appended
    assert not list(interrupted.glob("zagi*"))


@pytest.mark.parametrize(
    ("what", "content", "message"),
    [
        ("a list", b"[1, 2]", "a JSON list, not an object"),
        ("not utf-8", b"\xff\xfe{}", "not UTF-8 text"),
        ("no settings", b'{"format": 1}', "no settings object"),
        ("not json", b"{", "not JSON"),
    ],
)
def test_a_damaged_manifest_is_refused(
    interrupted: Path, what: str, content: bytes, message: str
) -> None:
    (store_path(interrupted) / MANIFEST_NAME).write_bytes(content)
    for resume in (True, False):
        with pytest.raises(FwlandError, match=f"^run store damaged: .*manifest.json: {message}"):
            run_sweep(replace(CONFIG, output_dir=str(interrupted), resume=resume))
    code, _, stderr = cli_sweep(
        "--airframe", "zagi", "--scenario", "approach", "--runs", "2",
        "--grid", "LNDFW_AIRSPD_MAX=6,8", "--resume", "-o", str(interrupted),
    )  # fmt: skip
    assert code == 2 and stderr.count("\n") == 1 and "run store damaged" in stderr


def _timeout(signum: int, frame: object) -> None:
    raise TimeoutError("blocked on the FIFO")


def test_store_files_that_are_not_files_are_refused(interrupted: Path) -> None:
    records = store_path(interrupted) / RECORDS_NAME
    records.unlink()
    os.mkfifo(records)  # opening it to read would block for ever: an alarm ends that
    previous = signal.signal(signal.SIGALRM, _timeout)
    signal.alarm(20)
    try:
        with pytest.raises(FwlandError, match=r"runs.jsonl: it is a FIFO \(named pipe\)"):
            run_sweep(replace(CONFIG, output_dir=str(interrupted), resume=True))
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    records.unlink()
    records.mkdir()
    with pytest.raises(FwlandError, match=r"runs.jsonl: it is a directory"):
        run_sweep(replace(CONFIG, output_dir=str(interrupted), resume=True))


def test_a_good_store_still_resumes(interrupted: Path) -> None:
    result = run_sweep(replace(CONFIG, output_dir=str(interrupted), resume=True))
    assert result.n_runs == 2 and result.n_failed == 2


# --- finding 13: caps on --runs and --jobs ---------------------------------------------------


def test_absurd_runs_and_jobs_are_refused(tmp_path: Path) -> None:
    out = str(tmp_path / "o")
    with pytest.raises(FwlandError, match=r"--runs 1000000000000: .* flights, more than 100000"):
        plan_sweep(replace(CONFIG, runs=10**12, output_dir=out))
    with pytest.raises(FwlandError, match=r"--jobs 1000000: must be at least 1 and at most 1024"):
        plan_sweep(replace(CONFIG, jobs=10**6, output_dir=out))
    code, _, stderr = cli_sweep("--runs", str(10**12), "-o", out)
    assert code == 2 and "more than 100000" in stderr
    assert not Path(out).exists()


def test_never_more_workers_than_tasks(failing: None, tmp_path: Path) -> None:
    with ProcessExecutor(8) as pool:
        assert dict(pool.imap_unordered(square, [3])) == {3: 9}
        assert len(pool._workers) == 1
    result = run_sweep(replace(CONFIG, runs=1, jobs=8, output_dir=str(tmp_path / "o")))
    assert "--jobs 8: only 1 flight(s) to run, so 1 worker process(es)" in result.notes


# --- finding 14: --params is not one of the reports ------------------------------------------


def test_params_file_among_the_reports_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "reports"
    out.mkdir()
    base = out / recommended_params_name("zagi", "kalman")
    base.write_text("1\t1\tLNDFW_VEL_Z_MAX\t2\t9\n")
    link = tmp_path / "mine.params"
    link.symlink_to(base)
    for given in (base, link):
        with pytest.raises(
            FwlandError, match=r"zagi_recommended_kalman_airspeed.params is the input file --params"
        ):
            run_sweep(replace(CONFIG, params_file=str(given), output_dir=str(out)))
    assert base.read_text() == "1\t1\tLNDFW_VEL_Z_MAX\t2\t9\n"
    assert sorted(p.name for p in out.iterdir()) == [base.name]
