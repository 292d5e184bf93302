"""Append-only store of finished runs, so an interrupted sweep resumes without loss (issue 6).

Layout, inside the sweep's output directory::

    .fwland-runs/
        manifest.json   format, fwland version, settings fingerprint, the settings, start time
        runs.jsonl      one line per finished run: {"key": KEY, "record": {...}}
        complete        written once the reports are written (the sweep finished)
        lock            flock-ed while a sweep writes here

Each record is one ``write`` of a whole line, then fsync: a process killed at any moment leaves
at most a torn last line (no line end), which readers ignore and :meth:`RunStore.open` with
``resume=True`` cuts off. Records are JSON (floats keep their exact value, NaN and inf
included), so reports written from the store are byte-identical whether the runs came from one
session or several.

Anything else is damage, reported as one line ``run store damaged: ...`` (exit 2) before any
flight is flown: a complete line that is not a record, a key given twice, a record the caller's
``check`` refuses (a key that is not a run of the sweep, a record without the fields or arrays
of the sweep's points), a manifest that is not a UTF-8 JSON object with settings, or a store
file that is not a regular file.

Usage (the sweep)::

    with RunStore.open(out_dir, settings, resume=resume) as store:
        todo = [t for t in tasks if t.key not in store.completed_keys]
        for task, outcome in executor.imap_unordered(run_one, todo):
            store.append(task.key, record_of(outcome))
        write_reports(store.sorted_records())   # atomically, marker last (fwland.io.atomic)
        store.mark_complete()
"""

from __future__ import annotations

import contextlib
import datetime as dt
import hashlib
import json
import math
import os
import stat
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

from fwland import __version__
from fwland.core.errors import FwlandError, InputFileError
from fwland.io.atomic import atomic_write_text, fsync_dir
from fwland.io.files import file_kind
from fwland.io.jsonsafe import json_safe

STORE_DIR = ".fwland-runs"
MANIFEST_NAME = "manifest.json"
RECORDS_NAME = "runs.jsonl"
COMPLETE_NAME = "complete"
LOCK_NAME = "lock"
FORMAT_VERSION = 1
#: settings differences listed in a refusal message before "and N more"
MAX_LISTED_DIFFERENCES = 4


def dumps(obj: Any) -> str:
    """Compact, deterministic JSON (key order kept, exact floats, NaN/inf allowed)."""
    return json.dumps(json_safe(obj, finite_only=False), separators=(",", ":"), ensure_ascii=False)


def normalize_settings(settings: Mapping[str, Any]) -> dict[str, Any]:
    """``settings`` as they read back from JSON (tuples become lists, numpy types plain)."""
    out: dict[str, Any] = json.loads(dumps(dict(settings)))
    return out


def fingerprint(settings: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON of ``settings`` (key order does not matter)."""
    canon = json.dumps(normalize_settings(settings), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canon.encode()).hexdigest()


def _flatten(obj: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(obj, dict) and obj:
        out: dict[str, Any] = {}
        for k, v in obj.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: obj}


def _short(value: Any, width: int = 60) -> str:
    text = "(not set)" if value is _MISSING else json.dumps(value)
    return text if len(text) <= width else text[: width - 3] + "..."


_MISSING = object()


def settings_differences(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """``["runs: was 20, now 50", ...]`` for each setting that differs (dotted names, sorted)."""
    a, b = _flatten(normalize_settings(old)), _flatten(normalize_settings(new))
    diffs = []
    for name in sorted(set(a) | set(b)):
        va, vb = a.get(name, _MISSING), b.get(name, _MISSING)
        same = va == vb or (
            isinstance(va, float) and isinstance(vb, float) and math.isnan(va) and math.isnan(vb)
        )
        if not same:
            diffs.append(f"{name}: was {_short(va)}, now {_short(vb)}")
    return diffs


def store_path(out_dir: str | os.PathLike[str]) -> Path:
    """The run store directory inside ``out_dir``."""
    return Path(out_dir) / STORE_DIR


class _Scan:
    """Result of reading runs.jsonl: keys in file order, (offset, length) per key, good length."""

    def __init__(self) -> None:
        self.index: dict[str, tuple[int, int]] = {}
        self.good_bytes = 0
        self.torn = False


#: ``check(key, record)``: None for a record the caller accepts, else what is wrong with it.
RecordCheck = Callable[[str, Any], "str | None"]


class StoreDamagedError(InputFileError):
    """The run store holds something a sweep did not write (one line, exit 2)."""


def damaged(where: Path | str, problem: str, store: Path | None = None) -> StoreDamagedError:
    """``run store damaged: WHERE: PROBLEM; delete STORE ...``."""
    fix = f"; delete {store} to start over, or sweep into a new -o DIR" if store else ""
    return StoreDamagedError(f"run store damaged: {where}: {problem}{fix}")


def _scan(path: Path, check: RecordCheck | None = None) -> _Scan:
    scan = _Scan()
    if not path.exists():
        return scan
    _check_regular(path)
    with open(path, "rb") as f:
        offset = 0
        for lineno, line in enumerate(f, start=1):
            if not line.endswith(b"\n"):  # a torn write: only ever the last line
                scan.torn = True
                break
            key, problem = _parse_line(line, check)
            if problem is None and key in scan.index:
                problem = f"run {key!r} appears twice (first at byte {scan.index[key][0]})"
            if problem is not None:
                raise damaged(f"{path} line {lineno}", problem, path.parent)
            scan.index[key] = (offset, len(line))
            offset += len(line)
            scan.good_bytes = offset
    return scan


def _parse_line(line: bytes, check: RecordCheck | None) -> tuple[str, str | None]:
    """(key, None) for a good record line, else (``""``, what is wrong with it)."""
    try:
        obj = json.loads(line)
    except (ValueError, RecursionError):
        return "", "not JSON"
    if not isinstance(obj, dict) or set(obj) != {"key", "record"}:
        return "", 'not a run record (expected {"key": ..., "record": {...}})'
    key, record = obj["key"], obj["record"]
    if not isinstance(key, str) or not isinstance(record, dict):
        return "", "not a run record (the key must be text, the record an object)"
    problem = check(key, record) if check is not None else None
    return key, problem


def _check_regular(path: Path) -> None:
    mode = os.lstat(path).st_mode
    if not stat.S_ISREG(mode):
        raise damaged(path, f"it is {file_kind(mode)}, not a regular file", path.parent)


class RunStore:
    """An open run store; use :meth:`open`."""

    def __init__(self, out_dir: Path, settings: dict[str, Any], scan: _Scan, lock_fd: int) -> None:
        self.out_dir = out_dir
        self.path = store_path(out_dir)
        self.settings = settings
        self._index = scan.index
        self._lock_fd: int | None = lock_fd
        self._fd: int | None = os.open(
            self.path / RECORDS_NAME, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644
        )

    # -- opening ------------------------------------------------------------------------------

    @classmethod
    def open(
        cls,
        out_dir: str | os.PathLike[str],
        settings: Mapping[str, Any],
        *,
        resume: bool,
        check: RecordCheck | None = None,
    ) -> RunStore:
        """Start a new store in ``out_dir`` or (``resume=True``) continue the interrupted one.

        ``settings`` are everything that changes the results (airframes, scenarios, runs, grid,
        base parameters, profile, sensor, airspeed path, seed, input file hashes; not jobs or
        executor); the fwland version is added. ``check(key, record)`` vets every stored record
        on resume. Raises :class:`FwlandError` when a new sweep would overwrite an interrupted
        one, when there is nothing to resume, when the settings differ, or when the store is
        damaged (:class:`StoreDamagedError`).
        """
        out = Path(out_dir)
        settings = normalize_settings({**settings, "fwland_version": __version__})
        path = store_path(out)
        if path.exists() and not path.is_dir():
            raise damaged(path, "not a directory", path)
        if resume and not (path / MANIFEST_NAME).exists():
            raise _nothing_to_resume(out)
        path.mkdir(parents=True, exist_ok=True)
        for name in (MANIFEST_NAME, RECORDS_NAME, COMPLETE_NAME, LOCK_NAME):
            if (path / name).exists() or (path / name).is_symlink():
                _check_regular(path / name)
        lock_fd = _lock(path, out)
        try:
            if resume:
                scan = cls._check_resumable(out, settings, check)
            else:
                cls._start_new(out, settings)
                scan = _Scan()
            return cls(out, settings, scan, lock_fd)
        except BaseException:
            os.close(lock_fd)
            raise

    @staticmethod
    def _check_resumable(
        out: Path, settings: dict[str, Any], check: RecordCheck | None = None
    ) -> _Scan:
        path = store_path(out)
        manifest = _read_manifest(path)
        if manifest is None:
            raise _nothing_to_resume(out)
        diffs = settings_differences(manifest["settings"], settings)
        if diffs:
            listed = "; ".join(diffs[:MAX_LISTED_DIFFERENCES])
            more = len(diffs) - MAX_LISTED_DIFFERENCES
            listed += f"; and {more} more" if more > 0 else ""
            raise FwlandError(
                f"--resume: this command's settings differ from the interrupted sweep in {out}: "
                f"{listed}. Rerun the original command with --resume, or start a new sweep "
                "with another -o DIR"
            )
        scan = _scan(path / RECORDS_NAME, check)
        if scan.torn:  # cut the torn line so the next append starts on a fresh line
            os.truncate(path / RECORDS_NAME, scan.good_bytes)
        (path / COMPLETE_NAME).unlink(missing_ok=True)
        return scan

    @staticmethod
    def _start_new(out: Path, settings: dict[str, Any]) -> None:
        path = store_path(out)
        records = path / RECORDS_NAME
        manifest = _read_manifest(path)
        unfinished = manifest is not None and not (path / COMPLETE_NAME).exists()
        n = len(_scan(records).index) if unfinished else 0
        if n > 0:  # an interrupted sweep with nothing stored yet has nothing to lose
            started = f", started {manifest.get('created_utc')}" if manifest else ""
            raise FwlandError(
                f"{out} holds an interrupted sweep ({n} runs done{started}): continue it with "
                f"--resume (same command), or write to a new directory with -o NEWDIR "
                f"(or delete {path} to discard it)"
            )
        for name in (COMPLETE_NAME, RECORDS_NAME, MANIFEST_NAME):
            (path / name).unlink(missing_ok=True)
        manifest = {
            "format": FORMAT_VERSION,
            "fwland_version": __version__,
            "fingerprint": fingerprint(settings),
            "created_utc": dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "settings": settings,
        }
        atomic_write_text(path / MANIFEST_NAME, json.dumps(manifest, indent=2) + "\n")

    # -- writing ------------------------------------------------------------------------------

    @property
    def completed_keys(self) -> frozenset[str]:
        """Keys of the runs already stored."""
        return frozenset(self._index)

    def __contains__(self, key: str) -> bool:
        return key in self._index

    def __len__(self) -> int:
        return len(self._index)

    def append(self, key: str, record: Mapping[str, Any]) -> None:
        """Persist one finished run (one write, fsynced). A key already stored is an error."""
        if self._fd is None:
            raise RuntimeError("run store is closed")
        if key in self._index:
            raise ValueError(f"run {key!r} is already in the run store")
        line = (dumps({"key": key, "record": dict(record)}) + "\n").encode()
        offset = os.lseek(self._fd, 0, os.SEEK_END)
        written = os.write(self._fd, line)
        while written < len(line):  # rare partial write
            written += os.write(self._fd, line[written:])
        os.fsync(self._fd)
        self._index[key] = (offset, len(line))

    def mark_complete(self) -> None:
        """Record that the sweep finished and its reports are written."""
        atomic_write_text(self.path / COMPLETE_NAME, f"{len(self._index)} runs\n")

    @property
    def is_complete(self) -> bool:
        return (self.path / COMPLETE_NAME).exists()

    # -- reading ------------------------------------------------------------------------------

    def records(self) -> Iterator[tuple[str, dict[str, Any]]]:
        """``(key, record)`` in the order they were stored (streamed from disk)."""
        with open(self.path / RECORDS_NAME, "rb") as f:
            for key, (offset, length) in list(self._index.items()):
                f.seek(offset)
                yield key, json.loads(f.read(length))["record"]

    def sorted_records(
        self, sort_key: Callable[[str], Any] | None = None
    ) -> Iterator[tuple[str, dict[str, Any]]]:
        """``(key, record)`` sorted by ``sort_key(key)`` (default: the key), read one at a time."""
        keys = sorted(self._index, key=sort_key)
        with open(self.path / RECORDS_NAME, "rb") as f:
            for key in keys:
                offset, length = self._index[key]
                f.seek(offset)
                yield key, json.loads(f.read(length))["record"]

    # -- closing ------------------------------------------------------------------------------

    def close(self) -> None:
        """Close the records file and release the lock."""
        for fd in (self._fd, self._lock_fd):
            if fd is not None:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._fd = self._lock_fd = None

    def __enter__(self) -> RunStore:
        return self

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def _nothing_to_resume(out: Path) -> FwlandError:
    return FwlandError(
        f"--resume: there is no interrupted sweep in {out} (no {STORE_DIR}/{MANIFEST_NAME}); "
        "run the command without --resume to start one"
    )


def _read_manifest(path: Path) -> dict[str, Any] | None:
    """The manifest (a JSON object with a ``settings`` object), None if there is none."""
    where = path / MANIFEST_NAME
    try:
        data = where.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise damaged(where, f"cannot be read ({exc.strerror})", path) from None
    try:
        manifest = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise damaged(where, "not UTF-8 text", path) from None
    except (ValueError, RecursionError):
        raise damaged(where, "not JSON", path) from None
    if not isinstance(manifest, dict):
        raise damaged(where, f"a JSON {type(manifest).__name__}, not an object", path)
    if not isinstance(manifest.get("settings"), dict):
        raise damaged(where, "no settings object", path)
    return manifest


def _lock(path: Path, out: Path) -> int:
    """Hold an exclusive flock on ``path/lock``: one sweep per output directory at a time."""
    fd = os.open(path / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        import fcntl
    except ImportError:  # not POSIX: no locking
        return fd
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        raise FwlandError(
            f"another fwland sweep is writing to {out} right now: wait for it to finish, "
            "or use another -o DIR"
        ) from None
    fsync_dir(path)
    return fd
