"""Atomic file writes: a reader sees the old file or the new one, never half of one.

Each write goes to a hidden temporary file in the target's directory (same file system), is
flushed and fsynced, then ``os.replace``-d over the target, and the directory is fsynced. If the
writer fails, the temporary file is removed and the old target, if any, is left untouched.

Only a regular file (or a new name) is ever replaced (:func:`fwland.io.files.output_target`): a
symlink to a file has the file it points to replaced, a character device (``/dev/null``) or a
FIFO is written through instead, and a directory, block device or socket is refused. The
temporaries are named ``.<name>.<random>.fwland-tmp[<suffix>]`` (:data:`TEMP_MARK`), so that
:func:`remove_temporaries` deletes only files fwland wrote.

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
import re
import shutil
import stat
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from fwland.io.files import check_replaceable, output_target

_UMASK: int | None = None
#: What marks a temporary file as fwland's: ``.<name>.<8 random chars>.fwland-tmp[<suffix>]``.
TEMP_MARK = ".fwland-tmp"
_TEMP_RE = re.compile(r"^\..+\.[a-z0-9_]{8}" + re.escape(TEMP_MARK) + r"(\.[A-Za-z0-9]+)?$")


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
    target, through = output_target(path)
    text = mode == "w"
    if through:  # a character device or a FIFO: write into it, never replace it
        with open(
            target, mode, encoding=encoding if text else None, newline=newline if text else None
        ) as f:
            yield f
        return
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=TEMP_MARK)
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
        check_replaceable(target)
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
    target, through = output_target(path)
    where = None if through else target.parent  # a device's directory is no place for temps
    fd, tmp_name = tempfile.mkstemp(
        dir=where, prefix=f".{target.stem}.", suffix=f"{TEMP_MARK}{target.suffix}"
    )
    os.close(fd)
    tmp = Path(tmp_name)
    if through:
        try:
            yield tmp
            with open(tmp, "rb") as src, open(target, "wb") as dst:
                shutil.copyfileobj(src, dst)
        finally:
            with contextlib.suppress(OSError):
                tmp.unlink()
        return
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


def is_temporary(name: str) -> bool:
    """True for the name of a temporary file fwland's atomic writers make (:data:`TEMP_MARK`)."""
    return _TEMP_RE.match(name) is not None


def remove_temporaries(directory: str | os.PathLike[str]) -> list[Path]:
    """Delete fwland's own temporaries left in ``directory`` by writers killed mid-write.

    Only regular files named like :func:`is_temporary` are deleted (not a user's ``.env.tmpl``
    or ``.notes.tmp``, not symlinks).
    """
    removed = []
    for p in Path(directory).glob(f".*{TEMP_MARK}*"):
        with contextlib.suppress(OSError):
            if is_temporary(p.name) and stat.S_ISREG(os.lstat(p).st_mode):
                p.unlink()
                removed.append(p)
    return removed
