"""Test-only fault injection (fwland.study.faults) is off by default and precise when on."""

from __future__ import annotations

from pathlib import Path

import pytest

from fwland.study.faults import FAULT_DIR_ENV, FAULT_ENV, injected_fault, maybe_inject
from fwland.study.process_pool import ProcessExecutor
from fwland.study.tasks import TaskFailure


def test_off_unless_the_variable_is_set(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(FAULT_ENV, raising=False)
    assert injected_fault("zagi/approach/1") is None
    maybe_inject("zagi/approach/1")


def test_patterns(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(FAULT_ENV, "diverge@zagi/approach/1; raise@x8/*;bogus@*")
    assert injected_fault("zagi/approach/1") == "diverge"
    assert injected_fault("zagi/approach/10") is None
    assert injected_fault("x8/loiter/0") == "raise"
    with pytest.raises(RuntimeError, match="injected divergence in run zagi/approach/1"):
        maybe_inject("zagi/approach/1")
    with pytest.raises(RuntimeError, match="injected fault in run x8/loiter/0"):
        maybe_inject("x8/loiter/0")


def inject_then_square(x: int) -> int:
    maybe_inject(f"run/{x}")
    return x * x


def test_exit_once_is_retried_by_the_pool(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv(FAULT_ENV, "exit_once@run/1;exit@run/2")
    monkeypatch.setenv(FAULT_DIR_ENV, str(tmp_path))
    with ProcessExecutor(2) as pool:  # spawned workers see the new environment
        out = dict(pool.imap_unordered(inject_then_square, range(4)))
    assert out[1] == 1 and out[0] == 0 and out[3] == 9
    assert isinstance(out[2], TaskFailure) and out[2].kind == "worker_died"
    assert "died running it, on each of 2 attempts" in out[2].reason
