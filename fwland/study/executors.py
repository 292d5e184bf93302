"""Executors for the simulation tier: one interface, local processes, in-process, or dask.

``executor.imap_unordered(fn, tasks)`` yields ``(task, outcome)`` pairs as tasks finish, in any
order; the caller orders its outputs deterministically (by task key). ``outcome`` is what
``fn(task)`` returned, or a :class:`~fwland.study.tasks.TaskFailure` when it did not:

* ``kind="exception"``: ``fn`` raised; ``reason`` is ``"Type: message"``. The other tasks go on.
* ``kind="timeout"``: the task ran longer than ``timeout_s`` (wall clock).
* ``kind="worker_died"``: the worker process running it died (``os._exit``, SIGKILL, a segfault
  in JSBSim) twice: a dead worker is replaced and its task retried once. The reason is the same
  text whichever executor saw it, so reports do not depend on the executor.

Implementations:

* :class:`~fwland.study.process_pool.ProcessExecutor`: ``jobs`` local worker processes
  (``spawn``), one task each at a time; a dead worker is replaced and its task retried once.
  ``make_executor`` uses it for every ``--jobs``, 1 included (one worker process: about 0.5 s
  to start, so that a crashing flight is survived there too).
* :class:`SerialExecutor` (here): in-process, for library use and tests; the same semantics
  except that a crash of the process itself cannot be survived.
* :class:`~fwland.study.dask_pool.DaskExecutor`: a ``dask.distributed`` cluster (the
  ``fwland[dask]`` extra), by scheduler address or a local cluster of ``jobs`` workers.

Running one task (exceptions and timeouts as data) is :mod:`fwland.study.tasks`.

Tasks and ``fn`` must be picklable (module-level functions, frozen dataclasses). Tasks are pulled
from the iterable lazily, a few per worker, so memory does not grow with the number of tasks.
Ctrl-C (KeyboardInterrupt) stops the workers and then propagates; no process is left behind.
Executors are context managers; ``close()`` stops their workers.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from types import TracebackType
from typing import Any, Protocol

from fwland.core.errors import FwlandError
from fwland.study.dask_pool import DaskExecutor
from fwland.study.process_pool import ProcessExecutor
from fwland.study.tasks import call_captured

EXECUTOR_KINDS = ("process", "dask")


class Executor(Protocol):
    """Runs ``fn`` over ``tasks``; yields ``(task, result | TaskFailure)`` in completion order.

    ``connect()`` checks what can be checked before any work (a remote dask scheduler is
    reachable and runs this fwland); FwlandError if not.
    """

    jobs: int

    def connect(self) -> None: ...

    def imap_unordered(
        self, fn: Callable[[Any], Any], tasks: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]: ...

    def close(self) -> None: ...

    def __enter__(self) -> Executor: ...

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None: ...


def make_executor(
    kind: str = "process",
    jobs: int | None = None,
    scheduler: str | None = None,
    *,
    timeout_s: float | None = None,
    max_workers: int | None = None,
) -> ProcessExecutor | DaskExecutor:
    """The executor for ``--executor KIND --jobs N --scheduler ADDRESS``.

    ``jobs=None`` means all cores; never more than ``max_workers`` (the number of tasks)
    workers are started. Raises :class:`FwlandError` for an unknown kind, ``jobs < 1`` or a
    scheduler address given without ``kind="dask"``.
    """
    if kind not in EXECUTOR_KINDS:
        raise FwlandError(f"--executor '{kind}' is unknown: use one of {', '.join(EXECUTOR_KINDS)}")
    if jobs is not None and jobs < 1:
        raise FwlandError(f"--jobs {jobs}: must be at least 1 (or leave it out for all cores)")
    if scheduler is not None and kind != "dask":
        raise FwlandError(
            f"--scheduler {scheduler} needs --executor dask (the process pool is local)"
        )
    n = jobs if jobs is not None else (os.cpu_count() or 1)
    if max_workers is not None:
        n = max(1, min(n, max_workers))
    if kind == "dask":
        return DaskExecutor(jobs=n, scheduler=scheduler, timeout_s=timeout_s)
    return ProcessExecutor(n, timeout_s=timeout_s)


class SerialExecutor:
    """Runs tasks one after the other in this process (``--jobs 1``)."""

    jobs = 1

    def __init__(self, *, timeout_s: float | None = None) -> None:
        self.timeout_s = timeout_s

    def imap_unordered(
        self, fn: Callable[[Any], Any], tasks: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        for task in tasks:
            yield task, call_captured(fn, task, self.timeout_s)

    def connect(self) -> None:
        """Nothing to check."""

    def close(self) -> None:
        """Nothing to stop."""

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
