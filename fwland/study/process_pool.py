"""Local worker processes for the simulation tier (``--executor process --jobs N``).

``jobs`` long-lived worker processes started with ``spawn`` (never ``fork``): JSBSim is not
thread safe, so each worker runs one task at a time. The parent hands one task to each idle
worker and watches both the result pipe and the process sentinel, so it knows exactly which task
a dead worker was running: the worker is replaced and its task retried once, then reported as
``worker_died``. Tasks are pulled from the iterable lazily, and a worker is started only when
there is a task for it (never more workers than tasks); Ctrl-C stops the workers and then
propagates. A worker whose parent died (the sweep was killed) exits at once and quietly: it
watches its parent process, and a result it can no longer send is dropped without a traceback.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

from fwland.core.errors import FwlandError
from fwland.study.tasks import (
    MAX_ATTEMPTS,
    TaskFailure,
    call_captured,
    timeout_failure,
    worker_died_failure,
)

#: how often a worker checks that the sweep that started it is still alive (s)
PARENT_POLL_S = 0.2


def _exit_with_parent(parent_pid: int) -> None:
    """Exit this worker at once, quietly, when its parent process is gone (SIGKILL/SIGTERM)."""
    while os.getppid() == parent_pid:
        time.sleep(PARENT_POLL_S)
    os._exit(0)


def _send(conn: Connection, message: Any) -> bool:
    """Send ``message``; False when the parent is gone (its end of the pipe closed)."""
    try:
        conn.send(message)
    except (BrokenPipeError, ConnectionResetError, EOFError, OSError):
        return False
    return True


def _worker_main(conn: Connection, parent_pid: int | None = None) -> None:
    """Worker loop: receive ``(task_id, fn, task)``, send back ``(task_id, outcome)``."""
    # The terminal's Ctrl-C reaches the whole process group: the parent handles it and stops us.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent_pid is not None:
        threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True).start()
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        task_id, fn, task = msg
        if not _send(conn, (_START, task_id)):  # the timeout counts from here
            return
        outcome = call_captured(fn, task)
        try:
            conn.send((task_id, outcome))
        except (BrokenPipeError, ConnectionResetError, EOFError, OSError):
            return  # the parent is gone: nobody wants the result
        except Exception as exc:  # the result does not pickle
            if not _send(conn, (task_id, TaskFailure("exception", f"result not sendable: {exc}"))):
                return


def _default_start_method() -> str:
    # spawn, not forkserver: a spawned worker sees the parent's environment and sys.path as they
    # are now (a forkserver keeps those of its own start), at ~0.3 s per worker start.
    return "spawn"


_EOF = ("eof", None)
_NO_TASK = object()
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
        self._peeked: Any = _NO_TASK  # pulled by has_next, not yet given an id

    def has_next(self) -> bool:
        """Whether :meth:`next_id` would give a task (pulls one from the source if needed)."""
        if self.retry or self._peeked is not _NO_TASK:
            return True
        if self._exhausted:
            return False
        try:
            self._peeked = next(self.source)
        except StopIteration:
            self._exhausted = True
            return False
        return True

    def next_id(self) -> int | None:
        """Id of the next task to run (a retry first), or None when there is none."""
        if self.retry:
            return self.retry.popleft()
        if not self.has_next():
            return None
        task, self._peeked = self._peeked, _NO_TASK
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
            target=_worker_main, args=(child_conn, os.getpid()), daemon=True, name="fwland-worker"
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

    def connect(self) -> None:
        """Nothing to check: workers start when there are tasks for them."""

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
                yield from self._collect(fn, feed)
        finally:
            if not ok:  # exception, Ctrl-C or the caller stopped early: stop everything now
                for w in self._workers:
                    self._kill(w)
                self._workers = []

    def _idle_worker(self) -> int | None:
        """Index of an idle worker (started now if there is room for one), or None."""
        for i, w in enumerate(self._workers):
            if w.task_id is None:
                if not w.process.is_alive():  # died while idle: not its next task's fault
                    self._kill(w)
                    self._workers[i] = self._start_worker()
                return i
        if len(self._workers) < self.jobs:
            self._workers.append(self._start_worker())
            return len(self._workers) - 1
        return None

    def _dispatch(self, fn: Callable[[Any], Any], feed: _Feed) -> None:
        """Give each idle worker a retry or the next task, starting workers only for tasks."""
        while feed.has_next():
            i = self._idle_worker()
            if i is None:
                return
            w = self._workers[i]
            tid = feed.next_id()
            assert tid is not None
            feed.pending[tid].attempts += 1
            w.task_id, w.started_s = tid, None
            with contextlib.suppress(BrokenPipeError, ConnectionResetError):
                w.conn.send((tid, fn, feed.pending[tid].task))  # a dead worker is seen later

    def _wait_timeout(self) -> float | None:
        if self.timeout_s is None:
            return None
        busy = [w.started_s for w in self._workers if w.started_s is not None]
        return max(0.0, min(busy) + self.timeout_s - time.monotonic()) if busy else None

    def _collect(self, fn: Callable[[Any], Any], feed: _Feed) -> Iterator[tuple[Any, Any]]:
        """Wait for at least one busy worker to finish, die or time out; yield what finished.
        A worker that finished gets its next task before its result is yielded, so it flies
        while the caller stores the result (the caller's time per result would otherwise be
        idle time of the worker)."""
        pending, retry = feed.pending, feed.retry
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
                done = pending.pop(tid).task
                self._dispatch(fn, feed)
                yield done, message[1]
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
                yield pending.pop(tid).task, timeout_failure(self.timeout_s)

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
        """Stop ``w``; a new worker starts when a task needs one."""
        self._kill(w)
        self._workers.remove(w)

    def _replace_dead(
        self, w: _Worker, pending: dict[int, _Pending], retry: deque[int]
    ) -> TaskFailure | None:
        """Replace a dead worker; retry its task once, then report it as ``worker_died``."""
        tid = w.task_id
        assert tid is not None
        w.process.join(timeout=5)
        self._replace(w)
        if pending[tid].attempts < MAX_ATTEMPTS:
            retry.append(tid)
            return None
        return worker_died_failure()
