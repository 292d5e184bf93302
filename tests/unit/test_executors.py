"""Executors: same result set whatever runs them; exceptions, timeouts and dead workers are data."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from fwland.core.errors import FwlandError
from fwland.study.executors import SerialExecutor, make_executor
from fwland.study.process_pool import ProcessExecutor
from fwland.study.tasks import TaskFailure, call_captured, worker_died_failure
from tests.helpers import (
    REPO,
    always_die,
    die_on_first_attempt,
    fail_on_three,
    sleep_task,
    square,
)


def segfault(x: int) -> int:
    if x == 0:
        os.kill(os.getpid(), signal.SIGSEGV)  # as a crash inside JSBSim would
    return x


def unpicklable_result(x: int) -> object:
    return lambda: x


# ---- tests ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def pool() -> ProcessExecutor:
    with ProcessExecutor(2) as ex:
        yield ex


def test_serial_and_process_give_the_same_result_set(pool: ProcessExecutor) -> None:
    serial = dict(SerialExecutor().imap_unordered(square, range(20)))
    parallel = dict(pool.imap_unordered(square, range(20)))
    assert serial == parallel == {x: x * x for x in range(20)}


def test_exceptions_are_data_and_the_others_go_on(pool: ProcessExecutor) -> None:
    for ex in (SerialExecutor(), pool):
        out = dict(ex.imap_unordered(fail_on_three, range(6)))
        assert out[3] == TaskFailure("exception", "ValueError: bad draw 3 second line")
        assert {k: v for k, v in out.items() if k != 3} == {0: 0, 1: 1, 2: 4, 4: 16, 5: 25}


def test_a_dead_worker_is_replaced_and_its_task_retried_once(
    pool: ProcessExecutor, tmp_path: Path
) -> None:
    out = dict(pool.imap_unordered(die_on_first_attempt, [(x, str(tmp_path)) for x in range(5)]))
    assert {k[0]: v for k, v in out.items()} == {0: 0, 1: 1, 2: 4, 3: 9, 4: 16}
    assert (tmp_path / "attempt-2").exists()


def test_a_task_that_kills_its_worker_twice_is_reported(
    pool: ProcessExecutor, tmp_path: Path
) -> None:
    out = dict(pool.imap_unordered(always_die, [(x, str(tmp_path)) for x in range(4)]))
    failure = out.pop((1, str(tmp_path)))
    assert isinstance(failure, TaskFailure)
    assert failure.kind == "worker_died"
    assert failure == worker_died_failure()  # the same text as dask's (issue 15 finding 9)
    assert len(list(tmp_path.iterdir())) == 2  # first attempt + one retry
    assert {k[0]: v for k, v in out.items()} == {0: 0, 2: 4, 3: 9}
    assert dict(pool.imap_unordered(square, [7])) == {7: 49}  # the pool still works


def test_a_segfault_is_reported(pool: ProcessExecutor) -> None:
    out = dict(pool.imap_unordered(segfault, range(3)))
    assert out[0] == TaskFailure(
        "worker_died", "the worker process died running it, on each of 2 attempts"
    )
    assert out[1] == 1 and out[2] == 2


def test_timeouts_are_data() -> None:
    with ProcessExecutor(2, timeout_s=0.5) as ex:
        t0 = time.monotonic()
        out = dict(ex.imap_unordered(sleep_task, [0.0, 30.0, 0.1]))
        assert time.monotonic() - t0 < 10
    assert out[0.0] == 0.0 and out[0.1] == 0.1
    assert out[30.0] == TaskFailure("timeout", "ran longer than the 0.5 s task timeout")
    serial = dict(SerialExecutor(timeout_s=0.3).imap_unordered(sleep_task, [30.0, 0.05]))
    assert serial == {
        30.0: out[30.0].__class__("timeout", "ran longer than the 0.3 s task timeout"),
        0.05: 0.05,
    }


def test_call_captured_timeout_does_not_leak_into_the_caller() -> None:
    for _ in range(20):
        assert call_captured(sleep_task, 0.0, timeout_s=0.001) in (
            0.0,
            TaskFailure("timeout", "ran longer than the 0.001 s task timeout"),
        )
    time.sleep(0.05)  # a late watchdog would raise here


def test_unpicklable_result_is_a_failure(pool: ProcessExecutor) -> None:
    out = dict(pool.imap_unordered(unpicklable_result, [1]))
    assert isinstance(out[1], TaskFailure) and out[1].kind == "exception"


def test_tasks_are_pulled_lazily(pool: ProcessExecutor) -> None:
    pulled: list[int] = []

    def source() -> object:
        for x in range(1000):
            pulled.append(x)
            yield x

    it = pool.imap_unordered(square, source())
    next(it)
    assert len(pulled) <= 4
    it.close()  # stopping early kills the workers; the pool restarts them on the next call
    assert dict(pool.imap_unordered(square, [3])) == {3: 9}


def test_make_executor_choices() -> None:
    with make_executor("process", 1) as ex:  # a worker process for --jobs 1 too (finding 17)
        assert isinstance(ex, ProcessExecutor) and ex.jobs == 1
    with make_executor("process", 8, max_workers=3) as ex:  # never more workers than tasks
        assert ex.jobs == 3
    with make_executor("process", 2) as ex:
        assert isinstance(ex, ProcessExecutor) and ex.jobs == 2
    with pytest.raises(FwlandError, match="--executor 'threads' is unknown: use one of process"):
        make_executor("threads", 2)
    with pytest.raises(FwlandError, match="--jobs 0: must be at least 1"):
        make_executor("process", 0)
    with pytest.raises(FwlandError, match="--scheduler tcp://h:8786 needs --executor dask"):
        make_executor("process", 2, "tcp://h:8786")


CTRL_C_SCRIPT = textwrap.dedent(
    """
    import time
    from tests.helpers import sleep_task
    from fwland.study.executors import ProcessExecutor
    ex = ProcessExecutor(2)
    it = ex.imap_unordered(sleep_task, [60.0] * 4)
    try:
        import threading
        def announce():
            while len(ex._workers) < 2 or not all(w.task_id is not None for w in ex._workers):
                time.sleep(0.05)
            print(" ".join(str(w.process.pid) for w in ex._workers), flush=True)
        threading.Thread(target=announce, daemon=True).start()
        list(it)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        raise
    """
)


def test_ctrl_c_stops_the_workers_and_propagates() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-c", CTRL_C_SCRIPT],
        cwd=REPO,  # python -c puts the working directory first on sys.path: tests.helpers
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    assert proc.stdout is not None
    pids = [int(p) for p in proc.stdout.readline().split()]
    assert len(pids) == 2
    os.killpg(proc.pid, signal.SIGINT)  # like Ctrl-C on a terminal: the whole process group
    out, err = proc.communicate(timeout=30)
    assert "interrupted" in out
    assert proc.returncode != 0 and "KeyboardInterrupt" in err
    for pid in pids:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
