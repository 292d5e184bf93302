"""A ``dask.distributed`` cluster for the simulation tier (``--executor dask``, the
``fwland[dask]`` extra): an existing one by scheduler address, or a
:class:`~distributed.LocalCluster` of ``jobs`` single-threaded worker processes. A dead worker is
handled by dask itself (the scheduler re-runs the task on another worker; the local cluster
allows one retry, a remote scheduler its own ``distributed.scheduler.allowed-failures``) and
reported as ``worker_died``. dask is imported only when a :class:`DaskExecutor` is made.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import signal
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from fwland.core.errors import FwlandError
from fwland.study.tasks import (
    MAX_ATTEMPTS,
    TaskFailure,
    call_captured,
    exception_reason,
    worker_died_failure,
)

#: tasks handed to dask ahead of the free workers, per worker (keeps workers busy, memory bounded)
DASK_TASKS_PER_WORKER = 2
DASK_INSTALL_HINT = 'pip install "fwland[dask]"'
#: how long to try to reach a remote scheduler before giving up (s)
CONNECT_TIMEOUT_S = 30.0


def dask_setup(worker: Any) -> None:
    """dask preload hook: local-cluster workers ignore Ctrl-C (the client stops them cleanly).

    The terminal sends SIGINT to the whole process group; without this each worker would print
    a KeyboardInterrupt traceback while the sweep shuts the cluster down.
    """
    with contextlib.suppress(ValueError):  # not in the main thread: leave it
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise FwlandError(
            f"--executor dask needs dask.distributed, which is not installed ({exc}); "
            f"install it with: {DASK_INSTALL_HINT}"
        ) from None
    return distributed


def _check_remote_workers(client: Any, scheduler: str) -> None:
    """Every worker of a remote cluster runs this fwland version (else each run would fail)."""
    from fwland import __version__  # read now, not at import: the version this client runs

    def probe() -> str:  # nested: cloudpickle sends it by value, so a worker without fwland
        try:  # answers instead of failing to unpickle it
            import fwland
        except ImportError:
            return "not installed"
        return str(fwland.__version__)

    found = client.run(probe, on_error="return")
    bad = {addr: v for addr, v in found.items() if v != __version__}
    if bad:
        addr, v = next(iter(bad.items()))
        v = v if isinstance(v, str) else exception_reason(v)
        raise FwlandError(
            f"--scheduler {scheduler}: {len(bad)} of {len(found)} dask workers do not run fwland "
            f"{__version__} (e.g. {addr}: {v}); install the same version on every worker: "
            f'pip install "fwland[dask]=={__version__}"'
        )


_TASK_KEY = re.compile(r"'?\b[\w.]+-[0-9a-f]{32}\b'?")


def _no_keys(exc: BaseException) -> str:
    """The exception's one-line reason without dask's random task keys (reports must not
    depend on the executor or the session)."""
    return _TASK_KEY.sub("a task", exception_reason(exc))


class DaskExecutor:
    """Runs tasks on a dask.distributed cluster: ``scheduler`` address, or a local cluster."""

    def __init__(
        self,
        jobs: int | None = None,
        scheduler: str | None = None,
        *,
        timeout_s: float | None = None,
        connect_timeout_s: float | None = None,
    ) -> None:
        self._distributed = _import_distributed()
        self.jobs = jobs if jobs is not None else (os.cpu_count() or 1)
        self.scheduler = scheduler
        self.timeout_s = timeout_s
        self.connect_timeout_s = (
            connect_timeout_s if connect_timeout_s is not None else CONNECT_TIMEOUT_S
        )
        self._client: Any = None
        self._cluster: Any = None

    def _ensure_client(self) -> Any:
        if self._client is not None:
            return self._client
        distributed = self._distributed
        if self.scheduler is None:
            import dask

            # A worker that dies twice on the same task -> KilledWorker -> "worker_died".
            # Saturation 1.0: a worker holds only the task it runs, so a death is charged to
            # that task alone, not to innocent tasks queued behind it.
            local_config = {
                "distributed.scheduler.allowed-failures": MAX_ATTEMPTS - 1,
                "distributed.scheduler.worker-saturation": 1.0,
            }
            with dask.config.set(local_config):
                self._cluster = distributed.LocalCluster(
                    n_workers=self.jobs,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0",  # any free port: 8787 may be taken
                    silence_logs=logging.CRITICAL,
                    preload=["fwland.study.dask_pool"],  # runs dask_setup() in each worker
                )
            self._client = distributed.Client(self._cluster, set_as_default=False)
        else:
            try:
                self._client = distributed.Client(
                    self.scheduler, timeout=self.connect_timeout_s, set_as_default=False
                )
            except (OSError, TimeoutError) as exc:
                raise FwlandError(
                    f"--scheduler {self.scheduler}: cannot connect to a dask scheduler there "
                    f"({exception_reason(exc)}); start one with `dask scheduler` and check "
                    "the address (tcp://HOST:8786)"
                ) from None
            n = len(self._client.scheduler_info().get("workers", {}))
            self.jobs = max(n, 1)
            try:
                _check_remote_workers(self._client, self.scheduler)
            except BaseException:
                self.close()
                raise
        return self._client

    def connect(self) -> None:
        """Connect to the remote scheduler now (a local cluster starts with the first task)."""
        if self.scheduler is not None:
            self._ensure_client()

    def imap_unordered(
        self, fn: Callable[[Any], Any], tasks: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        client = self._ensure_client()
        distributed = self._distributed
        source = iter(tasks)
        window = max(1, self.jobs * DASK_TASKS_PER_WORKER)
        in_flight: dict[Any, Any] = {}
        done = distributed.as_completed(loop=client.loop)

        def submit_more() -> None:
            while len(in_flight) < window:
                try:
                    task = next(source)
                except StopIteration:
                    return
                fut = client.submit(call_captured, fn, task, self.timeout_s, pure=False)
                in_flight[fut] = task
                done.add(fut)

        ok = False
        try:
            submit_more()
            while in_flight:
                fut = next(done)
                if fut.status in ("lost", "pending"):  # result lost with a dead worker:
                    done.add(fut)  # the scheduler recomputes it (deterministic, same result)
                    continue
                task = in_flight.pop(fut)
                outcome = self._outcome(fut)
                fut.release()
                submit_more()
                yield task, outcome
            ok = True
        finally:
            if not ok:
                with contextlib.suppress(Exception):
                    client.cancel(list(in_flight))
                self.close()

    def _outcome(self, fut: Any) -> Any:
        """The task's result, or a TaskFailure for a dead worker, a lost or cancelled future."""
        try:
            if fut.status == "finished":
                return fut.result()
            exc = fut.exception()
        except Exception as lost:  # cancelled (e.g. the scheduler restarted) or unreachable
            return TaskFailure("exception", f"dask lost the task: {_no_keys(lost)}")
        if isinstance(exc, self._distributed.KilledWorker):
            return worker_died_failure()  # dask's text names its random task key
        return TaskFailure("exception", _no_keys(exc))

    def close(self) -> None:
        """Close the client and, if we started it, the local cluster."""
        client, cluster = self._client, self._cluster
        self._client = self._cluster = None
        if client is not None:
            with contextlib.suppress(Exception):
                client.close()
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()

    def __enter__(self) -> DaskExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
