"""DaskExecutor on a 2-worker LocalCluster: same results as the process pool; failures are data."""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from fwland.core.errors import FwlandError
from fwland.study.dask_pool import DaskExecutor
from fwland.study.process_pool import ProcessExecutor
from fwland.study.tasks import TaskFailure
from tests.helpers import (
    always_die,
    die_on_first_attempt,
    fail_on_three,
    sleep_task,
    square,
)


@pytest.fixture(scope="module")
def dask_ex() -> Iterator[DaskExecutor]:
    with DaskExecutor(jobs=2, timeout_s=2.0) as ex:
        yield ex


def test_same_result_set_as_the_process_pool(dask_ex: DaskExecutor) -> None:
    with ProcessExecutor(2) as pool:
        local = dict(pool.imap_unordered(fail_on_three, range(30)))
    assert dict(dask_ex.imap_unordered(fail_on_three, range(30))) == local
    assert local[3] == TaskFailure("exception", "ValueError: bad draw 3 second line")
    assert dask_ex.jobs == 2


def test_timeout_is_data(dask_ex: DaskExecutor) -> None:
    t0 = time.monotonic()
    out = dict(dask_ex.imap_unordered(sleep_task, [30.0, 0.1]))
    assert time.monotonic() - t0 < 15
    assert out == {30.0: TaskFailure("timeout", "ran longer than the 2 s task timeout"), 0.1: 0.1}


def test_dead_workers_retried_once_then_reported(dask_ex: DaskExecutor, tmp_path: Path) -> None:
    once = tmp_path / "once"
    twice = tmp_path / "twice"
    once.mkdir()
    twice.mkdir()
    out = dict(dask_ex.imap_unordered(die_on_first_attempt, [(x, str(once)) for x in range(4)]))
    assert {k[0]: v for k, v in out.items()} == {0: 0, 1: 1, 2: 4, 3: 9}
    out = dict(dask_ex.imap_unordered(always_die, [(x, str(twice)) for x in range(3)]))
    failure = out.pop((1, str(twice)))
    assert isinstance(failure, TaskFailure) and failure.kind == "worker_died"
    assert len(list(twice.iterdir())) == 2
    assert {k[0]: v for k, v in out.items()} == {0: 0, 2: 4}


def test_unreachable_scheduler_is_a_clear_error() -> None:
    ex = DaskExecutor(jobs=1, scheduler="tcp://127.0.0.1:9", connect_timeout_s=1.0)
    with pytest.raises(FwlandError, match=r"--scheduler tcp://127.0.0.1:9: cannot connect"):
        list(ex.imap_unordered(square, [1]))


def test_missing_dask_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(FwlandError, match=r'pip install "fwland\[dask\]"'):
        DaskExecutor(jobs=1)


def test_an_existing_scheduler_by_address(dask_ex: DaskExecutor) -> None:
    list(dask_ex.imap_unordered(square, [1]))  # its cluster is up
    dask_ex._client.wait_for_workers(2, timeout=60)  # a worker killed above may be restarting
    address = dask_ex._cluster.scheduler_address  # stands in for a remote `dask scheduler`
    with DaskExecutor(scheduler=address) as ex:
        assert dict(ex.imap_unordered(fail_on_three, range(5))) == {
            0: 0,
            1: 1,
            2: 4,
            3: TaskFailure("exception", "ValueError: bad draw 3 second line"),
            4: 16,
        }
        assert ex.jobs == 2  # the cluster's size, not --jobs
    assert dict(dask_ex.imap_unordered(square, [3])) == {3: 9}  # the cluster is left running


def test_a_lost_future_is_a_failure(dask_ex: DaskExecutor) -> None:
    from distributed.client import FutureCancelledError

    class Lost:
        status = "cancelled"

        def exception(self) -> BaseException:
            raise FutureCancelledError(key="k", reason="scheduler-restart")

    failure = dask_ex._outcome(Lost())
    assert isinstance(failure, TaskFailure) and failure.kind == "exception"
    assert failure.reason.startswith("dask lost the task: FutureCancelledError")


def test_remote_workers_must_run_the_same_fwland(
    dask_ex: DaskExecutor, monkeypatch: pytest.MonkeyPatch
) -> None:
    list(dask_ex.imap_unordered(square, [1]))  # its cluster is up
    dask_ex._client.wait_for_workers(2, timeout=60)
    import fwland

    theirs = fwland.__version__
    monkeypatch.setattr(fwland, "__version__", "9.9.9")  # this client is "newer"
    ex = DaskExecutor(scheduler=dask_ex._cluster.scheduler_address)
    with pytest.raises(
        FwlandError,
        match=rf"2 of 2 dask workers do not run fwland 9.9.9 \(e.g. tcp://.*: {theirs}\)",
    ):
        list(ex.imap_unordered(square, [1]))
    assert ex._client is None  # closed again
