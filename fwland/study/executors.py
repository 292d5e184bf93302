"""Executors for the simulation tier: one interface, local processes, in-process, or dask.

``executor.imap_unordered(fn, tasks)`` yields ``(task, outcome)`` pairs as tasks finish, in any
order; the caller orders its outputs deterministically (by task key). ``outcome`` is what
``fn(task)`` returned, or a :class:`TaskFailure` when it did not:

* ``kind="exception"``: ``fn`` raised; ``reason`` is ``"Type: message"``. The other tasks go on.
* ``kind="timeout"``: the task ran longer than ``timeout_s`` (wall clock).
* ``kind="worker_died"``: the worker process running it died (``os._exit``, SIGKILL, a segfault
  in JSBSim) twice: a dead worker is replaced and its task retried once.

Implementations:

* :class:`SerialExecutor`: in-process, for ``jobs=1``; the same semantics except that a crash of
  the process itself cannot be survived.
* :class:`ProcessExecutor`: ``jobs`` long-lived worker processes started with ``spawn`` (never
  ``fork``): JSBSim is not thread safe, so each worker runs one task at a time. The parent hands
  one task to each idle worker and watches both the result pipe and the process sentinel, so it
  knows exactly which task a dead worker was running.
* :class:`DaskExecutor`: a ``dask.distributed`` cluster (the ``fwland[dask]`` extra): an existing
  one by scheduler address, or a :class:`~distributed.LocalCluster` of ``jobs`` single-threaded
  worker processes. A dead worker is handled by dask itself (the scheduler re-runs the task on
  another worker; the local cluster allows one retry, a remote scheduler its own
  ``distributed.scheduler.allowed-failures``) and reported as ``worker_died``.

Tasks and ``fn`` must be picklable (module-level functions, frozen dataclasses). Tasks are pulled
from the iterable lazily, a few per worker, so memory does not grow with the number of tasks.
Ctrl-C (KeyboardInterrupt) stops the workers and then propagates; no process is left behind.
Executors are context managers; ``close()`` stops their workers.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import multiprocessing as mp
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from types import TracebackType
from typing import Any, Literal, Protocol

from fwland.core.errors import FwlandError

EXECUTOR_KINDS = ("process", "dask")
FailureKind = Literal["exception", "timeout", "worker_died"]

#: a dead worker's task is run this many times in all before it is reported (issue 6: retry once)
MAX_ATTEMPTS = 2
#: tasks handed to dask ahead of the free workers, per worker (keeps workers busy, memory bounded)
DASK_TASKS_PER_WORKER = 2
DASK_INSTALL_HINT = 'pip install "fwland[dask]"'


@dataclass(frozen=True)
class TaskFailure:
    """Why a task produced no result: ``kind`` and a one-line ``reason``."""

    kind: FailureKind
    reason: str

    def __str__(self) -> str:
        return f"{self.kind}: {self.reason}"


class Executor(Protocol):
    """Runs ``fn`` over ``tasks``; yields ``(task, result | TaskFailure)`` in completion order."""

    jobs: int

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
) -> SerialExecutor | ProcessExecutor | DaskExecutor:
    """The executor for ``--executor KIND --jobs N --scheduler ADDRESS``.

    ``kind="process"`` with ``jobs=1`` gives a :class:`SerialExecutor`; ``jobs=None`` means all
    cores. Raises :class:`FwlandError` for an unknown kind, ``jobs < 1`` or a scheduler address
    given without ``kind="dask"``.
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
    if kind == "dask":
        return DaskExecutor(jobs=n, scheduler=scheduler, timeout_s=timeout_s)
    if n == 1:
        return SerialExecutor(timeout_s=timeout_s)
    return ProcessExecutor(n, timeout_s=timeout_s)


# --------------------------------------------------------------------------------------------
# Running one task: exceptions and timeouts become data
# --------------------------------------------------------------------------------------------


class _TaskTimeout(BaseException):
    """Raised asynchronously into a task that overran its time (BaseException: not swallowed)."""


def _exception_reason(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _async_raise(thread_id: int, exc_type: type[BaseException] | None) -> None:
    """Raise ``exc_type`` in thread ``thread_id`` at its next bytecode (``None`` clears it)."""
    obj = ctypes.py_object(exc_type) if exc_type is not None else None
    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread_id), obj)


def call_captured(fn: Callable[[Any], Any], task: Any, timeout_s: float | None = None) -> Any:
    """``fn(task)``, or a :class:`TaskFailure` if it raised or ran longer than ``timeout_s``.

    The timeout is a watchdog thread that raises into the running thread; it takes effect when
    the task next runs Python code (a JSBSim run steps from Python, so within one step).
    """
    if timeout_s is None:
        try:
            return fn(task)
        except Exception as exc:
            return TaskFailure("exception", _exception_reason(exc))
    lock = threading.Lock()
    state = {"done": False, "fired": False}
    thread_id = threading.get_ident()

    def fire() -> None:
        with lock:
            if not state["done"]:
                state["fired"] = True
                _async_raise(thread_id, _TaskTimeout)

    timer = threading.Timer(timeout_s, fire)
    timer.daemon = True
    try:
        try:
            timer.start()
            result = fn(task)
        finally:
            with lock:
                state["done"] = True
                if state["fired"]:  # raised but maybe not yet delivered: drop it
                    _async_raise(thread_id, None)
            timer.cancel()
    except _TaskTimeout:
        pass
    except Exception as exc:
        if not state["fired"]:
            return TaskFailure("exception", _exception_reason(exc))
    if state["fired"]:
        return _timeout_failure(timeout_s)
    return result


def _timeout_failure(timeout_s: float) -> TaskFailure:
    return TaskFailure("timeout", f"ran longer than the {timeout_s:g} s task timeout")


# --------------------------------------------------------------------------------------------
# Serial
# --------------------------------------------------------------------------------------------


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

    def close(self) -> None:
        """Nothing to stop."""

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# --------------------------------------------------------------------------------------------
# Local process pool with precise worker-death attribution
# --------------------------------------------------------------------------------------------


def _worker_main(conn: Connection) -> None:
    """Worker loop: receive ``(task_id, fn, task)``, send back ``(task_id, outcome)``."""
    # The terminal's Ctrl-C reaches the whole process group: the parent handles it and stops us.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        task_id, fn, task = msg
        conn.send((_START, task_id))  # the timeout counts from here, not from worker start-up
        outcome = call_captured(fn, task)
        try:
            conn.send((task_id, outcome))
        except Exception as exc:  # the result does not pickle
            conn.send((task_id, TaskFailure("exception", f"result not sendable: {exc}")))


def _default_start_method() -> str:
    # spawn, not forkserver: a spawned worker sees the parent's environment and sys.path as they
    # are now (a forkserver keeps those of its own start), at ~0.3 s per worker start.
    return "spawn"


def _death_reason(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        return f"killed by {name}"
    return f"exit code {exitcode}"


_EOF = ("eof", None)
_START = "start"


@dataclass
class _Worker:
    process: Any  # multiprocessing.process.BaseProcess
    conn: Connection
    task_id: int | None = None
    started_s: float | None = None  # when the worker reported it began the task


@dataclass
class _Pending:
    task: Any
    attempts: int = 0


class _Feed:
    """Tasks pulled lazily from the caller's iterable, plus those to retry (by internal id)."""

    def __init__(self, source: Iterator[Any]) -> None:
        self.source = source
        self.pending: dict[int, _Pending] = {}
        self.retry: deque[int] = deque()
        self._count = 0
        self._exhausted = False

    def next_id(self) -> int | None:
        """Id of the next task to run (a retry first), or None when there is none."""
        if self.retry:
            return self.retry.popleft()
        if self._exhausted:
            return None
        try:
            task = next(self.source)
        except StopIteration:
            self._exhausted = True
            return None
        tid, self._count = self._count, self._count + 1
        self.pending[tid] = _Pending(task)
        return tid


class ProcessExecutor:
    """``jobs`` worker processes; one task per worker at a time; dead workers are replaced."""

    def __init__(
        self, jobs: int, *, timeout_s: float | None = None, start_method: str | None = None
    ) -> None:
        if jobs < 1:
            raise FwlandError(f"--jobs {jobs}: must be at least 1")
        self.jobs = jobs
        self.timeout_s = timeout_s
        self._ctx: Any = mp.get_context(start_method or _default_start_method())
        self._workers: list[_Worker] = []

    # -- worker lifecycle --------------------------------------------------------------------

    def _start_worker(self) -> _Worker:
        parent_conn, child_conn = self._ctx.Pipe(duplex=True)
        process = self._ctx.Process(
            target=_worker_main, args=(child_conn,), daemon=True, name="fwland-worker"
        )
        process.start()
        child_conn.close()
        return _Worker(process, parent_conn)

    def _kill(self, worker: _Worker) -> None:
        with contextlib.suppress(Exception):
            worker.conn.close()
        if worker.process.is_alive():
            worker.process.kill()
        worker.process.join(timeout=5)

    def close(self) -> None:
        """Stop all workers (politely, then by force)."""
        workers, self._workers = self._workers, []
        for w in workers:
            with contextlib.suppress(Exception):
                w.conn.send(None)
        deadline = time.monotonic() + 2.0
        for w in workers:
            w.process.join(timeout=max(0.0, deadline - time.monotonic()))
        for w in workers:
            self._kill(w)

    def __enter__(self) -> ProcessExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- the scheduling loop -----------------------------------------------------------------

    def imap_unordered(
        self, fn: Callable[[Any], Any], tasks: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        feed = _Feed(iter(tasks))
        ok = False
        try:
            while True:
                self._dispatch(fn, feed)
                if not any(w.task_id is not None for w in self._workers):
                    ok = True
                    return
                yield from self._collect(feed.pending, feed.retry)
        finally:
            if not ok:  # exception, Ctrl-C or the caller stopped early: stop everything now
                for w in self._workers:
                    self._kill(w)
                self._workers = []

    def _dispatch(self, fn: Callable[[Any], Any], feed: _Feed) -> None:
        """Start missing workers; give each idle one a retry or the next task."""
        while len(self._workers) < self.jobs:
            self._workers.append(self._start_worker())
        for i, w in enumerate(self._workers):
            if w.task_id is not None:
                continue
            if not w.process.is_alive():  # died while idle: not its next task's fault
                self._kill(w)
                w = self._workers[i] = self._start_worker()
            tid = feed.next_id()
            if tid is None:
                return
            feed.pending[tid].attempts += 1
            w.task_id, w.started_s = tid, None
            with contextlib.suppress(BrokenPipeError, ConnectionResetError):
                w.conn.send((tid, fn, feed.pending[tid].task))  # a dead worker is seen later

    def _wait_timeout(self) -> float | None:
        if self.timeout_s is None:
            return None
        busy = [w.started_s for w in self._workers if w.started_s is not None]
        return max(0.0, min(busy) + self.timeout_s - time.monotonic()) if busy else None

    def _collect(
        self, pending: dict[int, _Pending], retry: deque[int]
    ) -> Iterator[tuple[Any, Any]]:
        """Wait for at least one busy worker to finish, die or time out; yield what finished."""
        busy = [w for w in self._workers if w.task_id is not None]
        handles: list[Any] = [w.conn for w in busy] + [w.process.sentinel for w in busy]
        ready = set(wait(handles, timeout=self._wait_timeout()))
        now = time.monotonic()
        for w in busy:
            tid = w.task_id
            assert tid is not None
            message = self._receive(w) if (w.conn in ready or w.process.sentinel in ready) else None
            if message is not None and message[0] == _START:
                w.started_s = now
                message = self._receive(w)  # the result may be there already
            if message is not None and message != _EOF:
                w.task_id = w.started_s = None
                yield pending.pop(tid).task, message[1]
            elif message == _EOF or w.process.sentinel in ready or not w.process.is_alive():
                outcome = self._replace_dead(w, pending, retry)
                if outcome is not None:
                    yield pending.pop(tid).task, outcome
            elif (
                self.timeout_s is not None
                and w.started_s is not None
                and now - w.started_s >= self.timeout_s
            ):
                self._replace(w)
                yield pending.pop(tid).task, _timeout_failure(self.timeout_s)

    def _receive(self, w: _Worker) -> tuple[Any, Any] | None:
        """The worker's ``(task_id, outcome)``, ``_EOF`` if its pipe is closed, else ``None``."""
        try:
            if w.conn.poll():
                msg: tuple[int, Any] = w.conn.recv()
                return msg
        except Exception:  # EOF, or a message cut short by the worker's death
            return _EOF
        return None

    def _replace(self, w: _Worker) -> None:
        self._kill(w)
        self._workers[self._workers.index(w)] = self._start_worker()

    def _replace_dead(
        self, w: _Worker, pending: dict[int, _Pending], retry: deque[int]
    ) -> TaskFailure | None:
        """Replace a dead worker; retry its task once, then report it as ``worker_died``."""
        tid = w.task_id
        assert tid is not None
        w.process.join(timeout=5)
        reason = _death_reason(w.process.exitcode)
        self._replace(w)
        if pending[tid].attempts < MAX_ATTEMPTS:
            retry.append(tid)
            return None
        return TaskFailure(
            "worker_died", f"worker process died ({reason}) on each of {MAX_ATTEMPTS} attempts"
        )


# --------------------------------------------------------------------------------------------
# dask.distributed
# --------------------------------------------------------------------------------------------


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
    from fwland import __version__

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
        v = v if isinstance(v, str) else _exception_reason(v)
        raise FwlandError(
            f"--scheduler {scheduler}: {len(bad)} of {len(found)} dask workers do not run fwland "
            f"{__version__} (e.g. {addr}: {v}); install the same version on every worker: "
            f'pip install "fwland[dask]=={__version__}"'
        )


class DaskExecutor:
    """Runs tasks on a dask.distributed cluster: ``scheduler`` address, or a local cluster."""

    def __init__(
        self,
        jobs: int | None = None,
        scheduler: str | None = None,
        *,
        timeout_s: float | None = None,
        connect_timeout_s: float = 30.0,
    ) -> None:
        self._distributed = _import_distributed()
        self.jobs = jobs if jobs is not None else (os.cpu_count() or 1)
        self.scheduler = scheduler
        self.timeout_s = timeout_s
        self.connect_timeout_s = connect_timeout_s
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
                    preload=["fwland.study.executors"],  # runs dask_setup() in each worker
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
                    f"({_exception_reason(exc)}); start one with `dask scheduler` and check "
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
            return TaskFailure("exception", f"dask lost the task: {_exception_reason(lost)}")
        if isinstance(exc, self._distributed.KilledWorker):
            return TaskFailure(
                "worker_died", f"dask worker process died running it ({_exception_reason(exc)})"
            )
        return TaskFailure("exception", _exception_reason(exc))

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
