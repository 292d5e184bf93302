"""Atomic file writes: a reader sees the old file or the new one, never half of one.

Each write goes to a hidden temporary file in the target's directory (same file system), is
flushed and fsynced, then ``os.replace``-d over the target, and the directory is fsynced. If the
writer fails, the temporary file is removed and the old target, if any, is left untouched.

The sweep's "complete" pattern (issue 6) built on it:

1. At the start of a sweep, :func:`remove_stale` deletes the completion markers (the
   ``<airframe>.json`` sidecars) the sweep will write, so an old report set cannot pass for the
   result of this run.
2. Runs are persisted in the run store (:mod:`fwland.study.runstore`) as they finish; no report
file is
   written while the sweep runs.
3. At the end, every report (CSV, PNG, .params) is written from the run store with
   :func:`atomic_write_text` / :func:`atomic_open`, and the ``<airframe>.json`` marker last.
   A sweep that fails or is interrupted before step 3 leaves no ``<airframe>.json``: readers
   (and people) treat a report set without it as incomplete.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

_UMASK: int | None = None


def _file_mode() -> int:
    """Mode for new files: 0o666 minus the umask, like ``open()`` gives (mkstemp gives 0o600)."""
    global _UMASK
    if _UMASK is None:
        _UMASK = os.umask(0)
        os.umask(_UMASK)
    return 0o666 & ~_UMASK


def fsync_dir(directory: str | os.PathLike[str]) -> None:
    """fsync a directory so a rename in it survives a power cut (no-op where unsupported)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_open(
    path: str | os.PathLike[str], mode: str = "w", *, encoding: str = "utf-8", newline: str = ""
) -> Iterator[IO[Any]]:
    """Open ``path`` for writing so that it appears complete or not at all.

    ``mode`` is ``"w"`` (text, ``encoding``, ``newline=""`` so ``csv`` controls line ends) or
    ``"wb"``. For writers that take a file object, e.g. ``fig.savefig(f, format="png")``.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open mode must be 'w' or 'wb', got {mode!r}")
    target = Path(path)
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    text = mode == "w"
    with (
        _replacing(Path(tmp_name), target),
        os.fdopen(
            fd, mode, encoding=encoding if text else None, newline=newline if text else None
        ) as f,
    ):
        yield f
        f.flush()
        os.fsync(f.fileno())


@contextlib.contextmanager
def _replacing(tmp: Path, target: Path) -> Iterator[None]:
    """Around the writing of ``tmp``: then ``tmp`` becomes ``target`` (with the mode ``open()``
    would give, the directory fsynced); on any error ``tmp`` is removed, ``target`` untouched."""
    try:
        yield
        os.chmod(tmp, _file_mode())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    fsync_dir(target.parent)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_open(path, "wb") as f:
        f.write(data)


def atomic_write_text(path: str | os.PathLike[str], text: str, *, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (no newline translation: ``"\\n"`` stays ``"\\n"``)."""
    with atomic_open(path, "w", encoding=encoding) as f:
        f.write(text)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path (same directory, same suffix) that becomes ``path`` on success.

    For writers that insist on a file name; the temporary name keeps ``path``'s suffix so
    format detection by extension works.
    """
    target = Path(path)
    fd, tmp_name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.stem}.", suffix=f".tmp{target.suffix}"
    )
    os.close(fd)
    tmp = Path(tmp_name)
    with _replacing(tmp, target):
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())


def remove_stale(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """Delete the given completion markers if present (start of a sweep); returns those removed."""
    removed = []
    for p in map(Path, paths):
        try:
            p.unlink()
        except FileNotFoundError:
            continue
        removed.append(p)
    if removed:
        fsync_dir(removed[0].parent)
    return removed


def remove_temporaries(directory: str | os.PathLike[str]) -> list[Path]:
    """Delete temporaries left in ``directory`` by writers killed mid-write (``.NAME.*.tmp*``)."""
    removed = []
    for p in Path(directory).glob(".*.tmp*"):
        if p.is_file() and ".tmp" in p.name:
            with contextlib.suppress(OSError):
                p.unlink()
                removed.append(p)
    return removed
