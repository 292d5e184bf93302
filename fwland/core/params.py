"""PX4 parameters of the land detector, auto-disarm and launch detection (SPEC 2.4, 9.2).

One registry drives everything: :func:`param_specs` combines the per-name metadata below (unit,
MAVLink type, description) with each profile's (default, min, max) from
:mod:`fwland.core.profiles`. :class:`ParamSet` is a frozen, validated set of values for one profile.

Names are PX4's. ``LNDFW_VELI_MAX`` and ``LNDFW_XYACC_MAX`` name the same acceleration threshold
(SPEC 2.4) and both are accepted in every profile; the profile's own PX4 name is the canonical
key. Reports keep the user's spelling: use :func:`display_name`.

Values are kept as given (float64); the detector rounds them to float32 like PX4's
``param_get``. The ``.params`` helpers at the bottom are thin text <-> value conversions; the
two file functions only add reading/atomic writing around them.
"""

from __future__ import annotations

import difflib
import math
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from fwland.core.errors import InputFileError, ParamError
from fwland.core.profiles import DEFAULT_PROFILE, PROFILES, Profile, get_profile
from fwland.io.atomic import atomic_open

#: MAVLink MAV_PARAM_TYPE values used by PX4 (SPEC 9.2).
MAV_PARAM_TYPE_INT32 = 6
MAV_PARAM_TYPE_REAL32 = 9

#: The two PX4 names of the horizontal-acceleration threshold (SPEC 2.4).
ACCEL_NAMES = ("LNDFW_XYACC_MAX", "LNDFW_VELI_MAX")

#: name -> (unit, MAV_PARAM_TYPE, description). Units are PX4's (deg/s for LNDFW_ROT_MAX).
_META: dict[str, tuple[str, int, str]] = {
    "LNDFW_AIRSPD_MAX": ("m/s", 9, "landed only while filtered airspeed F_as is below this"),
    "LNDFW_XYACC_MAX": ("m/s^2", 9, "landed only while filtered horizontal accel F_acc is below"),
    "LNDFW_VELI_MAX": (
        "m/s",
        9,
        "threshold on filtered horizontal specific force F_acc (m/s^2, despite the name)",
    ),
    "LNDFW_VEL_XY_MAX": ("m/s", 9, "landed only while filtered ground speed F_xy is below this"),
    "LNDFW_VEL_Z_MAX": ("m/s", 9, "landed only while filtered |vz| F_z is below this"),
    "LNDFW_TRIG_TIME": ("s", 9, "conditions must hold this long before landed is declared"),
    "LNDFW_ROT_MAX": ("deg/s", 9, "body-rate limit, checked only when both speeds are invalid"),
    "COM_DISARM_LAND": ("s", 9, "auto-disarm after landed this long (after a takeoff); <=0 off"),
    "COM_DISARM_PRFLT": ("s", 9, "auto-disarm if no takeoff this long after arming; <=0 off"),
    "FW_LAUN_DETCN_ON": ("bool", 6, "launch detection (hand/catapult) on; holds landed meanwhile"),
    "FW_LAUN_AC_THLD": ("m/s^2", 9, "launch when acceleration stays above this"),
    "FW_LAUN_AC_T": ("s", 9, "... for longer than this"),
    "FW_LAUN_MOT_DEL": ("s", 9, "motor stays idle this long after the launch is detected"),
}


@dataclass(frozen=True)
class ParamSpec:
    """One PX4 parameter in one profile (SPEC 2.4).

    ``min``/``max`` are inclusive; ``-inf``/``inf`` mean no bound. ``aliases`` are other
    accepted names (LNDFW_VELI_MAX <-> LNDFW_XYACC_MAX).
    """

    name: str
    unit: str
    default: float
    min: float
    max: float
    doc: str
    profile: str
    mav_type: int = MAV_PARAM_TYPE_REAL32
    aliases: tuple[str, ...] = ()

    @property
    def is_integer(self) -> bool:
        """INT32 parameters (bools) accept whole numbers only."""
        return self.mav_type == MAV_PARAM_TYPE_INT32

    def range_text(self) -> str:
        """``[2, 30] m/s`` style, ``-`` for a missing bound."""
        lo = "-" if math.isinf(self.min) else _fmt(self.min)
        hi = "-" if math.isinf(self.max) else _fmt(self.max)
        return f"[{lo}, {hi}] {self.unit}"

    def check(self, value: float, given_name: str | None = None) -> float:
        """``value`` as float if valid for this parameter, else :class:`ParamError`."""
        shown = given_name or self.name
        v = float(value)
        if not math.isfinite(v):
            raise ParamError(
                f"{shown} = {value!r} {self.unit} is not a finite number; {self._hint()}"
            )
        if not self.min <= v <= self.max:
            raise ParamError(
                f"{shown} = {_fmt(v)} {self.unit} is outside the {self.profile} range "
                f"{self.range_text()}; {self._hint()}"
            )
        if self.is_integer and not v.is_integer():
            raise ParamError(f"{shown} = {_fmt(v)} must be a whole number (0 or 1); {self._hint()}")
        return v

    def _hint(self) -> str:
        return f"list them with 'fwland params --profile {self.profile}'"


def _fmt(v: float) -> str:
    """Short, exact-enough text for a parameter value (no float noise)."""
    return f"{v:.10g}"


def _build_specs(profile: Profile) -> Mapping[str, ParamSpec]:
    specs: dict[str, ParamSpec] = {}
    for name, (default, lo, hi) in profile.params.items():
        unit, mav_type, doc = _META[name]
        aliases = tuple(a for a in ACCEL_NAMES if a != name) if name in ACCEL_NAMES else ()
        specs[name] = ParamSpec(name, unit, default, lo, hi, doc, profile.name, mav_type, aliases)
    return MappingProxyType(specs)


_SPECS: dict[str, Mapping[str, ParamSpec]] = {n: _build_specs(p) for n, p in PROFILES.items()}


def param_specs(profile: str = DEFAULT_PROFILE) -> Mapping[str, ParamSpec]:
    """Canonical name -> :class:`ParamSpec` for ``profile`` (display order)."""
    if profile not in _SPECS:  # profiles added at run time (tests) get built on demand
        _SPECS[profile] = _build_specs(get_profile(profile))
    return _SPECS[profile]


def canonical_name(name: str, profile: str = DEFAULT_PROFILE) -> str:
    """The profile's PX4 name for ``name`` (case-insensitive, aliases resolved)."""
    specs = param_specs(profile)
    key = name.strip().upper()
    if key in specs:
        return key
    for spec in specs.values():
        if key in spec.aliases:
            return spec.name
    raise ParamError(_unknown_message(name, profile))


def display_name(name: str, profile: str = DEFAULT_PROFILE) -> str:
    """The name as the user spelled it (upper case), after checking it is known.

    Reports name a parameter the way the user did (SPEC 2.4): ``LNDFW_VELI_MAX`` stays
    ``LNDFW_VELI_MAX`` even in px4-1.18 where PX4 calls it ``LNDFW_XYACC_MAX``.
    """
    canonical_name(name, profile)
    return name.strip().upper()


def _unknown_message(name: str, profile: str) -> str:
    specs = param_specs(profile)
    known = list(specs) + [a for s in specs.values() for a in s.aliases]
    close = difflib.get_close_matches(name.strip().upper(), known, n=3, cutoff=0.5)
    elsewhere = [p for p in PROFILES if p != profile and name.strip().upper() in param_specs(p)]
    msg = f"unknown parameter {name!r} in profile {profile}"
    prof = PROFILES.get(profile)
    if name.strip().upper() == "LNDFW_TRIG_TIME" and prof and prof.fixed_trig_time_s is not None:
        msg += f" (the trigger time is fixed at {prof.fixed_trig_time_s:g} s there)"
    if elsewhere:
        msg += f" (it exists in {', '.join(elsewhere)})"
    if close:
        msg += f"; closest: {', '.join(close)}"
    return msg + f"; list them with 'fwland params --profile {profile}'"


@dataclass(frozen=True)
class ParamSet:
    """A complete, validated set of parameter values for one profile.

    ``values`` maps canonical PX4 names to floats (missing names get the profile default on
    construction; aliases are accepted and resolved). ``ps["LNDFW_VELI_MAX"]`` works in every
    profile. Vary with :meth:`with_values`.
    """

    profile: str
    values: Mapping[str, float]

    def __post_init__(self) -> None:
        specs = param_specs(self.profile)
        given: dict[str, float] = {}
        for name, value in dict(self.values).items():
            canon = canonical_name(name, self.profile)
            if canon in given:
                raise ParamError(f"{name} sets {canon} a second time; give it once")
            given[canon] = specs[canon].check(value, name.strip().upper())
        full = {n: given.get(n, float(s.default)) for n, s in specs.items()}
        object.__setattr__(self, "values", MappingProxyType(full))

    def __getitem__(self, name: str) -> float:
        value = self.values.get(name)  # fast path: canonical PX4 names
        return value if value is not None else self.values[canonical_name(name, self.profile)]

    def __contains__(self, name: object) -> bool:
        if not isinstance(name, str):
            return False
        try:
            canonical_name(name, self.profile)
        except ParamError:
            return False
        return True

    def __iter__(self) -> Iterator[str]:
        return iter(self.values)

    def __hash__(self) -> int:
        return hash((self.profile, tuple(self.values.items())))

    def __reduce__(self) -> tuple[type[ParamSet], tuple[str, dict[str, float]]]:
        return (type(self), (self.profile, dict(self.values)))  # mappingproxy does not pickle

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ParamSet):
            return NotImplemented
        return self.profile == other.profile and dict(self.values) == dict(other.values)

    def get(self, name: str, default: float | None = None) -> float | None:
        """The value of ``name``, or ``default`` when the profile has no such parameter."""
        if name not in self:
            return default
        return self[name]

    def with_values(self, overrides: Mapping[str, float]) -> ParamSet:
        """A new validated set with some values changed (aliases accepted)."""
        merged = dict(self.values)
        seen: dict[str, str] = {}
        for name, value in overrides.items():
            canon = canonical_name(name, self.profile)
            if canon in seen:
                raise ParamError(f"{name} and {seen[canon]} both set {canon}; give it once")
            seen[canon] = name
            merged[canon] = float(value)
        return ParamSet(self.profile, merged)

    def changed(self) -> dict[str, float]:
        """Values that differ from the profile defaults."""
        specs = param_specs(self.profile)
        return {n: v for n, v in self.values.items() if v != specs[n].default}

    @property
    def profile_data(self) -> Profile:
        """The :class:`~fwland.core.profiles.Profile` these values belong to."""
        return get_profile(self.profile)

    def as_dict(self) -> dict[str, float]:
        """Canonical name -> value, in registry order."""
        return dict(self.values)


def make_params(
    profile: str = DEFAULT_PROFILE, overrides: Mapping[str, float] | None = None
) -> ParamSet:
    """The profile defaults with ``overrides`` applied (validated, aliases accepted)."""
    get_profile(profile)
    return ParamSet(profile, dict(overrides or {}))


def merge_values(profile: str, *layers: Mapping[str, float]) -> dict[str, float]:
    """Merge value layers (file, then ``--set``...) by canonical name; later layers win."""
    out: dict[str, float] = {}
    for layer in layers:
        for name, value in layer.items():
            out[canonical_name(name, profile)] = float(value)
    return out


def _split_assignment(item: str, what: str, example: str) -> tuple[str, str]:
    name, sep, value = item.partition("=")
    if not sep or not name.strip() or not value.strip():
        raise ParamError(f"{what} {item!r} is not NAME=VALUE (example: {example})")
    return name.strip(), value.strip()


def _parse_float(text: str, name: str, spec: ParamSpec) -> float:
    try:
        return float(text)
    except ValueError:
        raise ParamError(
            f"{name}: {text!r} is not a number (unit {spec.unit}, range {spec.range_text()})"
        ) from None


def parse_assignments(items: Sequence[str], profile: str = DEFAULT_PROFILE) -> dict[str, float]:
    """``["NAME=VALUE", ...]`` (``--set``) -> {user name: value}, each value validated.

    Keys keep the user's spelling (upper-cased) so reports can name them that way.
    """
    out: dict[str, float] = {}
    canon_seen: dict[str, str] = {}
    for item in items:
        name, text = _split_assignment(item, "--set", "LNDFW_AIRSPD_MAX=8")
        canon = canonical_name(name, profile)
        shown = name.upper()
        if canon in canon_seen:
            raise ParamError(f"{shown} is set twice (also as {canon_seen[canon]}); give it once")
        spec = param_specs(profile)[canon]
        out[shown] = spec.check(_parse_float(text, shown, spec), shown)
        canon_seen[canon] = shown
    return out


#: Grid axes longer than this are almost certainly a typo in STEP.
MAX_GRID_VALUES = 10_000


def _grid_values(name: str, text: str, spec: ParamSpec) -> tuple[float, ...]:
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3 or not all(p.strip() for p in parts):
            raise ParamError(
                f"--grid {name}={text}: use START:STOP:STEP (example: {name}=4:10:0.5)"
            )
        start, stop, step = (_parse_float(p, name, spec) for p in parts)
        if not step > 0 or stop < start:
            raise ParamError(
                f"--grid {name}={text}: need STEP > 0 and STOP >= START (example: {name}=4:10:0.5)"
            )
        span = (stop - start) / step
        if not math.isfinite(span):  # inf or nan bounds (found by tests/property/test_fuzz_params)
            raise ParamError(f"--grid {name}={text}: START, STOP and STEP must be finite numbers")
        count = math.floor(span + 1e-9) + 1  # STOP inclusive within 1e-9 STEP
        if count > MAX_GRID_VALUES:
            raise ParamError(
                f"--grid {name}={text} gives {count} values; at most {MAX_GRID_VALUES}"
            )
        values = tuple(round(start + i * step, 12) for i in range(count))
    else:
        parts = text.split(",")
        if not all(p.strip() for p in parts):
            raise ParamError(f"--grid {name}={text}: empty value in list (example: {name}=4,6,8)")
        values = tuple(_parse_float(p.strip(), name, spec) for p in parts)
        if len(set(values)) != len(values):
            raise ParamError(f"--grid {name}={text}: a value is listed twice")
    return tuple(spec.check(v, name) for v in values)


def parse_grid(
    items: Sequence[str], profile: str = DEFAULT_PROFILE
) -> dict[str, tuple[float, ...]]:
    """``["NAME=START:STOP:STEP" | "NAME=V1,V2,..."]`` -> {user name: values}.

    START:STOP:STEP includes STOP when it lies on the step grid within a 1e-9 STEP
    tolerance (``4:10:0.5`` gives 13 values). Every value is range-checked.
    """
    out: dict[str, tuple[float, ...]] = {}
    canon_seen: dict[str, str] = {}
    for item in items:
        name, text = _split_assignment(item, "--grid", "LNDFW_AIRSPD_MAX=4:10:0.5")
        canon = canonical_name(name, profile)
        shown = name.upper()
        if canon in canon_seen:
            raise ParamError(
                f"{shown} is gridded twice (also as {canon_seen[canon]}); give it once"
            )
        out[shown] = _grid_values(shown, text, param_specs(profile)[canon])
        canon_seen[canon] = shown
    return out


# --- QGroundControl .params (SPEC 9.2) ---------------------------------------------------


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


def format_table(params: ParamSet) -> str:
    """The ``fwland params`` table: name, value, default, range, unit, description."""
    profile = params.profile_data
    rows = [("name", "value", "default", "range", "description")]
    for name, spec in param_specs(params.profile).items():
        shown = name + (f" (alias {', '.join(spec.aliases)})" if spec.aliases else "")
        rows.append((shown, _fmt(params[name]), _fmt(spec.default), spec.range_text(), spec.doc))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = [
        f"profile {profile.name}: PX4 {profile.px4_release}, {profile.rate_hz:g} Hz; "
        f"{profile.notes}"
    ]
    if profile.fixed_trig_time_s is not None:
        lines.append(f"landed trigger time fixed at {profile.fixed_trig_time_s:g} s")
    for r in rows:
        lines.append(
            "  ".join(c.ljust(w) for c, w in zip(r[:4], widths, strict=True)) + "  " + r[4]
        )
    return "\n".join(lines)
