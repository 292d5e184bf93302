"""What kind of file a path is, checked before fwland reads or writes it (issue 15).

Every reader and writer of fwland goes through these checks:

- **Inputs are regular files** (:func:`open_input`, :func:`read_input_text`,
  :func:`check_input_file`). A directory, a device (``/dev/zero`` would be read forever), a FIFO
  or a socket is refused with one line naming it. The type is checked with ``stat`` before the
  file is opened (opening some devices has side effects) and again on the open descriptor.
- **Outputs are never renamed over anything but a regular file** (:func:`output_target`, used
  by :mod:`fwland.io.atomic`). A regular file (or a symlink to one: the file it points to is
  replaced, the link stays) and a new name are written atomically, temp file + rename. A
  character device (``/dev/null``, a terminal) or a FIFO is *written through*: opened and written
  like ``cat > NAME`` would, never replaced. A directory, a block device (a disk) or a socket is
  refused.
- **An output is never one of the inputs** (:func:`check_not_an_input`): the same file by
  device and inode, so a symlink or a hard link to the input is caught too.

Errors are :class:`~fwland.core.errors.InputFileError` (a :class:`FwlandError`: one line, exit 2).
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import IO

from fwland.core.errors import InputFileError

PathLike = str | os.PathLike[str]


def file_kind(mode: int) -> str:
    """What a non-regular file is, in words."""
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _where(what: str, path: PathLike) -> str:
    return f"cannot read {what} {os.fspath(path)}" if what else f"cannot read {os.fspath(path)}"


def check_input_file(path: PathLike, what: str = "") -> Path:
    """``path`` if it names an existing regular file (symlinks followed), else InputFileError.

    ``what`` (e.g. ``"parameter file"``) names the file in the message.
    """
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise InputFileError(f"{_where(what, p)}: no such file") from None
    except OSError as exc:
        raise InputFileError(f"{_where(what, p)}: {exc.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise InputFileError(
            f"{_where(what, p)}: it is {file_kind(st.st_mode)}, not a regular file; give a file"
        )
    return p


def open_input(path: PathLike, what: str = "") -> IO[bytes]:
    """Open a regular file for reading in binary mode (see :func:`check_input_file`)."""
    p = check_input_file(path, what)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise InputFileError(f"{_where(what, p)}: {exc.strerror}") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):  # swapped for something else since the check
        os.close(fd)
        raise InputFileError(f"{_where(what, p)}: it is {file_kind(mode)}, not a regular file")
    return os.fdopen(fd, "rb")


def read_input_text(path: PathLike, what: str = "", *, encoding: str = "utf-8") -> str:
    """The text of a regular file; InputFileError naming it when it cannot be read or decoded."""
    with open_input(path, what) as f:
        try:
            data = f.read()
        except OSError as exc:
            raise InputFileError(f"{_where(what, path)}: {exc.strerror}") from None
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise InputFileError(
            f"{_where(what, path)}: not {encoding.removesuffix('-sig').upper()} text "
            f"(byte {exc.start}: {exc.reason})"
        ) from None


def output_target(path: PathLike) -> tuple[Path, bool]:
    """Where to write ``path`` and how: ``(target, write_through)``.

    ``write_through`` is True for a character device or a FIFO, or a name under ``/dev`` or
    ``/proc`` such as ``/dev/stdout`` (write into it, never replace it); else ``target`` is the
    regular file to replace atomically (symlinks resolved, so the link survives) or a new name.
    A directory, block device, socket or other file type -> InputFileError.
    """
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        return Path(os.path.realpath(p)), False  # new (a dangling symlink: where it points)
    except OSError as exc:
        raise InputFileError(f"cannot write {p}: {exc.strerror}") from None
    if stat.S_ISREG(st.st_mode) and not _is_stream_name(p):
        return Path(os.path.realpath(p)), False
    if stat.S_ISREG(st.st_mode) or stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode):
        return p, True
    raise InputFileError(
        f"cannot write {p}: it is {file_kind(st.st_mode)}, not a regular file; fwland writes "
        "regular files (and writes through character devices and FIFOs); choose a file name"
    )


def _is_stream_name(p: Path) -> bool:
    """``/dev/stdout``, ``/dev/fd/N``, ``/proc/self/fd/N``...: a stream even when it resolves to
    a regular file (a redirected stdout), so it is written through, never renamed over."""
    return os.path.abspath(p).startswith(("/dev/", "/proc/"))


def check_replaceable(target: Path) -> None:
    """Just before a rename over ``target``: it is absent or still a regular file."""
    try:
        st = os.lstat(target)
    except FileNotFoundError:
        return
    if not stat.S_ISREG(st.st_mode):
        raise InputFileError(
            f"cannot write {target}: it became {file_kind(st.st_mode)} while fwland was writing; "
            "nothing was replaced"
        )


def same_file(a: PathLike, b: PathLike) -> bool:
    """True when ``a`` and ``b`` are the same existing file (device and inode; links followed)."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return False
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def check_not_an_input(
    outputs: Iterable[tuple[str, PathLike]], inputs: Mapping[str, PathLike | None]
) -> None:
    """Refuse an output that is one of the inputs (also through a symlink or a hard link).

    ``outputs``: ``(option, path)`` pairs (e.g. ``("-o", "out.csv")``); ``inputs``: option ->
    path (``None`` entries are skipped).
    """
    for out_option, out in outputs:
        for in_option, src in inputs.items():
            if src is not None and same_file(out, src):
                raise InputFileError(
                    f"{out_option} {os.fspath(out)} is the input file {in_option} "
                    f"{os.fspath(src)}: writing it would replace the input; choose another "
                    "output name"
                )
