"""QGroundControl ``.params`` files (SPEC 9.2): parse and format the text, read and write files.

Tab-separated lines ``Vehicle-Id Component-Id Name Value Type``; ``#`` lines are comments.
Reading keeps every line so that writing back changes only the values given (the user's file
stays byte for byte otherwise). Names and ranges come from
:func:`fwland.core.params.param_specs`; files are written atomically
(:func:`fwland.io.atomic.atomic_open`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from fwland.core.errors import InputFileError, ParamError
from fwland.core.params import canonical_name, make_params, param_specs
from fwland.core.profiles import DEFAULT_PROFILE, MAV_PARAM_TYPE_INT32
from fwland.io.atomic import atomic_open


@dataclass(frozen=True)
class ParamsEntry:
    """One data line of a .params file (``line_no`` counts from 1)."""

    line_no: int
    vehicle_id: int
    component_id: int
    name: str
    value: float
    mav_type: int


@dataclass(frozen=True)
class ParamsFile:
    """A parsed .params file: every line kept, values for the names the profile knows.

    ``values`` maps the file's own names (known ones) to floats, ready for
    :func:`make_params`; ``unknown`` lists the other names (reported, not fatal).
    """

    source: str
    profile: str
    lines: tuple[str, ...]
    entries: tuple[ParamsEntry, ...]
    values: Mapping[str, float]
    unknown: tuple[str, ...]

    @property
    def vehicle_id(self) -> int | None:
        """Vehicle-Id of the first data line (None for a file without data lines)."""
        return self.entries[0].vehicle_id if self.entries else None

    @property
    def component_id(self) -> int | None:
        """Component-Id of the first data line."""
        return self.entries[0].component_id if self.entries else None


def _parse_line(line: str, line_no: int, source: str) -> ParamsEntry:
    fields = line.rstrip("\r\n").split("\t")
    where = f"{source} line {line_no}"
    if len(fields) != 5:
        raise ParamError(
            f"{where}: expected 5 TAB-separated fields (Vehicle-Id Component-Id Name Value "
            f"Type), got {len(fields)}: {line.strip()[:60]!r}"
        )
    try:
        vid, cid, mtype = int(fields[0]), int(fields[1]), int(fields[4])
        value = float(fields[3])
    except ValueError:
        raise ParamError(f"{where}: unparsable number in {line.strip()[:60]!r}") from None
    return ParamsEntry(line_no, vid, cid, fields[2].strip(), value, mtype)


def parse_params_text(
    text: str, profile: str = DEFAULT_PROFILE, source: str = "<params>"
) -> ParamsFile:
    """Parse .params text; malformed lines and out-of-range known values -> ParamError."""
    lines = tuple(text.splitlines())
    entries: list[ParamsEntry] = []
    values: dict[str, float] = {}
    unknown: list[str] = []
    seen: dict[str, int] = {}  # canonical name -> line number
    for i, line in enumerate(lines, start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        entry = _parse_line(line, i, source)
        entries.append(entry)
        try:
            canon = canonical_name(entry.name, profile)
        except ParamError:
            unknown.append(entry.name)
            continue
        if canon in seen:
            raise ParamError(
                f"{source} line {i}: {entry.name} sets {canon} again (already on line "
                f"{seen[canon]}); keep one of the two lines"
            )
        seen[canon] = i
        try:
            values[entry.name.upper()] = param_specs(profile)[canon].check(entry.value, entry.name)
        except ParamError as exc:
            raise ParamError(f"{source} line {i}: {exc}") from None
    return ParamsFile(source, profile, lines, tuple(entries), values, tuple(unknown))


def read_params_file(path: str | os.PathLike[str], profile: str = DEFAULT_PROFILE) -> ParamsFile:
    """Read a QGroundControl .params file (SPEC 9.2). Unknown names are listed, not fatal."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(f"cannot read parameter file {os.fspath(path)}: {exc}") from None
    return parse_params_text(text, profile, os.fspath(path))


def format_value(value: float, mav_type: int) -> str:
    """A value as written in a .params file: whole numbers for INT32, shortest float else."""
    if mav_type == MAV_PARAM_TYPE_INT32:
        return str(int(value))
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def format_params_text(
    values: Mapping[str, float],
    base: ParamsFile | None = None,
    vehicle_id: int = 1,
    component_id: int = 1,
    profile: str = DEFAULT_PROFILE,
) -> str:
    """.params text: ``base`` lines kept (values of ``values`` replaced), new names appended."""
    specs = param_specs(profile)
    pending = {canonical_name(n, profile): (n.upper(), float(v)) for n, v in values.items()}
    out: list[str] = []
    if base is None:
        out.append(f"# fwland parameters, profile {profile}")
        out.append("# Vehicle-Id\tComponent-Id\tName\tValue\tType")
        base_lines: tuple[str, ...] = ()
    else:
        base_lines = base.lines
    by_line = {e.line_no: e for e in base.entries} if base else {}
    for i, line in enumerate(base_lines, start=1):
        entry = by_line.get(i)
        canon = _maybe_canonical(entry.name, profile) if entry else None
        if entry is None or canon not in pending:
            out.append(line)
            continue
        _, value = pending.pop(canon)
        fields = line.split("\t")
        fields[3] = format_value(value, entry.mav_type)
        out.append("\t".join(fields))
    for canon, (shown, value) in pending.items():
        spec = specs[canon]
        name = shown if shown in (canon, *spec.aliases) else canon
        out.append(
            f"{vehicle_id}\t{component_id}\t{name}\t{format_value(value, spec.mav_type)}\t"
            f"{spec.mav_type}"
        )
    return "\n".join(out) + "\n"


def _maybe_canonical(name: str, profile: str) -> str | None:
    try:
        return canonical_name(name, profile)
    except ParamError:
        return None


def write_params_file(
    path: str | os.PathLike[str],
    values: Mapping[str, float],
    base: ParamsFile | None = None,
    vehicle_id: int = 1,
    component_id: int = 1,
    profile: str = DEFAULT_PROFILE,
) -> None:
    """Write a .params file QGC can load, atomically (temp file + rename).

    ``values`` (names as the user gave them; validated) replace the matching lines of
    ``base``; every other line of ``base`` is kept byte for byte; names not in ``base`` are
    appended with ``vehicle_id``/``component_id``.
    """
    make_params(profile, values)  # validate before touching the disk
    text = format_params_text(values, base, vehicle_id, component_id, profile)
    target = Path(path)
    try:
        with atomic_open(target, "w", newline="\n") as fh:
            fh.write(text)
    except OSError as exc:
        raise InputFileError(f"cannot write parameter file {target}: {exc}") from None
