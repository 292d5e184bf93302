"""Atomic writes: a reader sees the old file or the new one; a failed write leaves the old one."""

from __future__ import annotations

import os
import stat
import threading
from pathlib import Path

import pytest

from fwland.io.atomic import (
    atomic_open,
    atomic_path,
    atomic_write_bytes,
    atomic_write_text,
    remove_stale,
    remove_temporaries,
)


def test_write_text_and_bytes(tmp_path: Path) -> None:
    p = tmp_path / "a.csv"
    atomic_write_text(p, "x,y\r\n1,2\n")
    assert p.read_bytes() == b"x,y\r\n1,2\n"  # no newline translation
    atomic_write_bytes(p, b"\x00\x01")
    assert p.read_bytes() == b"\x00\x01"
    assert os.listdir(tmp_path) == ["a.csv"]
    mode = stat.S_IMODE(p.stat().st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask


def test_a_failing_writer_leaves_the_old_file_and_no_temporaries(tmp_path: Path) -> None:
    p = tmp_path / "report.csv"
    atomic_write_text(p, "old\n")
    with pytest.raises(RuntimeError, match="boom"), atomic_open(p) as f:
        f.write("new, half")
        raise RuntimeError("boom")
    assert p.read_text() == "old\n"
    with pytest.raises(KeyboardInterrupt), atomic_path(tmp_path / "fig.png") as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path
        tmp.write_bytes(b"partial")
        raise KeyboardInterrupt
    assert sorted(os.listdir(tmp_path)) == ["report.csv"]


def test_no_partial_file_is_ever_visible(tmp_path: Path) -> None:
    p = tmp_path / "big.csv"
    versions = [f"{i}," * 200_000 for i in range(2)]
    atomic_write_text(p, versions[0])
    seen: list[int] = []
    stop = threading.Event()

    def reader() -> None:
        while not stop.is_set():
            text = p.read_text()
            seen.append(versions.index(text) if text in versions else -1)

    t = threading.Thread(target=reader)
    t.start()
    try:
        for i in range(20):
            atomic_write_text(p, versions[i % 2])
    finally:
        stop.set()
        t.join()
    assert seen and -1 not in seen  # the reader read, and only whole versions


def test_atomic_path_for_writers_that_want_a_name(tmp_path: Path) -> None:
    with atomic_path(tmp_path / "fig.png") as tmp:
        tmp.write_bytes(b"PNG")
        assert not (tmp_path / "fig.png").exists()
    assert (tmp_path / "fig.png").read_bytes() == b"PNG"
    assert os.listdir(tmp_path) == ["fig.png"]


def test_remove_stale_and_temporaries(tmp_path: Path) -> None:
    (tmp_path / "zagi.json").write_text("{}")
    (tmp_path / ".zagi.csv.abcd1234.fwland-tmp").write_text("half")
    (tmp_path / "zagi.csv").write_text("keep")
    assert remove_stale([tmp_path / "zagi.json", tmp_path / "x8.json"]) == [tmp_path / "zagi.json"]
    assert remove_temporaries(tmp_path) == [tmp_path / ".zagi.csv.abcd1234.fwland-tmp"]
    assert os.listdir(tmp_path) == ["zagi.csv"]


def test_bad_mode() -> None:
    with pytest.raises(ValueError, match="mode must be 'w' or 'wb'"), atomic_open("x", "a"):
        pass
