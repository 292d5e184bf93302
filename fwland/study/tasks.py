"""Running one task so that whatever happens becomes data (:class:`TaskFailure`), for every
executor of :mod:`fwland.study.executors`: an exception is ``kind="exception"`` with a one-line
reason, a task over its wall-clock budget ``kind="timeout"`` (a watchdog thread raises into it),
and a worker process that died ``kind="worker_died"`` (set by the pools)."""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

FailureKind = Literal["exception", "timeout", "worker_died"]

#: a dead worker's task is run this many times in all before it is reported (issue 6: retry once)
MAX_ATTEMPTS = 2


@dataclass(frozen=True)
class TaskFailure:
    """Why a task produced no result: ``kind`` and a one-line ``reason``."""

    kind: FailureKind
    reason: str

    def __str__(self) -> str:
        return f"{self.kind}: {self.reason}"


class _TaskTimeout(BaseException):
    """Raised asynchronously into a task that overran its time (BaseException: not swallowed)."""


def exception_reason(exc: BaseException) -> str:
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
            return TaskFailure("exception", exception_reason(exc))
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
            return TaskFailure("exception", exception_reason(exc))
    if state["fired"]:
        return timeout_failure(timeout_s)
    return result


def worker_died_failure() -> TaskFailure:
    """A task whose worker process died on every attempt: the same text for every executor (the
    exit code or signal is not known to all of them; reports must not depend on the executor)."""
    return TaskFailure(
        "worker_died", f"the worker process died running it, on each of {MAX_ATTEMPTS} attempts"
    )


def timeout_failure(timeout_s: float) -> TaskFailure:
    return TaskFailure("timeout", f"ran longer than the {timeout_s:g} s task timeout")
