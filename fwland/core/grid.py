"""Parameter values from the command line, and the one grid expansion (DESIGN rule 7).

``--set NAME=VALUE`` text -> :func:`parse_assignments`; ``--grid NAME=START:STOP:STEP`` or
``NAME=V1,V2,...`` text -> :func:`parse_grid`. The library takes the parsed values (mappings of
the user's names to floats); only the CLI parses text. Every check is driven by the profile's
:class:`~fwland.core.params.ParamSpec`: names and aliases, units in the messages, ranges. With
``profile=None`` (``fwland replay --profile auto``, where the profile comes from the log) only
the syntax and the names are checked here (a fixed-wing or a multicopter name), and the ranges
when the values meet the profile (:func:`validate_grid`,
:meth:`~fwland.core.params.ParamSet.with_values`).

The expansion, used by parsing, the default sweep grid and every grid evaluation:
:func:`grid_axis` (START..STOP by STEP, STOP included within 1e-9 STEP) and
:func:`grid_points` / :func:`grid_values` (the cartesian product, first axis slowest).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from itertools import product

from fwland.core.errors import ParamError
from fwland.core.params import ParamSet, ParamSpec, canonical_name, param_specs
from fwland.core.profiles import DEFAULT_PROFILE
from fwland.core.profiles_mc import MC_PROFILES

#: Grid axes longer than this are almost certainly a typo in STEP.
MAX_GRID_VALUES = 10_000


def grid_axis(start: float, stop: float, step: float) -> tuple[float, ...]:
    """``start, start + step, ...`` up to ``stop`` (included within 1e-9 step), rounded to 12
    decimals so that ``4:10:0.5`` gives 13 exact-looking values. ``step > 0``, finite bounds."""
    count = math.floor((stop - start) / step + 1e-9) + 1
    return tuple(round(start + i * step, 12) for i in range(count))


def grid_values(grid: Mapping[str, Sequence[float]]) -> tuple[tuple[float, ...], ...]:
    """Every combination of the axes of ``grid`` (the first axis varies slowest)."""
    return tuple(tuple(float(x) for x in combo) for combo in product(*grid.values()))


def grid_points(base: ParamSet, grid: Mapping[str, Sequence[float]]) -> tuple[ParamSet, ...]:
    """``base`` with each combination of :func:`grid_values` applied, in the same order."""
    names = list(grid)
    return tuple(base.with_values(dict(zip(names, v, strict=True))) for v in grid_values(grid))


def validate_grid(
    grid: Mapping[str, Sequence[float]], profile: str = DEFAULT_PROFILE
) -> dict[str, tuple[float, ...]]:
    """``grid`` with every name known in ``profile``, given once, and every value in range."""
    out: dict[str, tuple[float, ...]] = {}
    seen: dict[str, str] = {}
    for name, values in grid.items():
        shown, spec = _claim(name, profile, seen, "gridded")
        out[shown] = tuple(spec.check(v, shown) for v in values)
    return out


def _unpinned_profile(name: str) -> str:
    """The profile whose spec parses ``name`` before a log has chosen one (``profile=None``):
    the default fixed-wing profile, else the newest multicopter profile that has it (a
    multicopter log's LNDMC_* / MPC_*); the default one when none has it (its error names it)."""
    specs = param_specs(DEFAULT_PROFILE)
    upper = name.strip().upper()
    if upper in specs or any(upper in spec.aliases for spec in specs.values()):
        return DEFAULT_PROFILE
    return next((p for p in MC_PROFILES if upper in param_specs(p)), DEFAULT_PROFILE)


def _claim(
    name: str, profile: str | None, seen: dict[str, str], verb: str
) -> tuple[str, ParamSpec]:
    """``name`` upper-cased and its spec in ``profile`` (the default one's for None); naming a
    parameter a second time, under any alias, is a :class:`ParamError` (``seen``: canonical ->
    first spelling)."""
    prof = profile if profile is not None else _unpinned_profile(name)
    canon = canonical_name(name, prof)
    shown = name.strip().upper()
    if canon in seen:
        raise ParamError(f"{shown} is {verb} twice (also as {seen[canon]}); give it once")
    seen[canon] = shown
    return shown, param_specs(prof)[canon]


def _items(
    items: Sequence[str], profile: str | None, option: str, example: str, verb: str
) -> Iterator[tuple[str, str, ParamSpec]]:
    """(name as shown, value text, spec) of each ``NAME=...`` item, checked one by one."""
    seen: dict[str, str] = {}
    for item in items:
        name, text = _split_assignment(item, option, example)
        shown, spec = _claim(name, profile, seen, verb)
        yield shown, text, spec


def _split_assignment(item: str, what: str, example: str) -> tuple[str, str]:
    name, sep, value = item.partition("=")
    if not sep or not name.strip() or not value.strip():
        raise ParamError(f"{what} {item!r} is not NAME=VALUE (example: {example})")
    return name.strip(), value.strip()


def _parse_float(text: str, name: str, spec: ParamSpec, with_range: bool) -> float:
    try:
        return float(text)
    except ValueError:
        where = (
            f"unit {spec.unit}, range {spec.range_text()}" if with_range else f"unit {spec.unit}"
        )
        raise ParamError(f"{name}: {text!r} is not a number ({where})") from None


def parse_assignments(
    items: Sequence[str], profile: str | None = DEFAULT_PROFILE
) -> dict[str, float]:
    """``["NAME=VALUE", ...]`` (``--set``) -> {user name: value}, each value validated.

    Keys keep the user's spelling (upper-cased) so reports can name them that way. With
    ``profile=None`` the ranges are left to the profile the values meet later.
    """
    out: dict[str, float] = {}
    for shown, text, spec in _items(items, profile, "--set", "LNDFW_AIRSPD_MAX=8", "set"):
        value = _parse_float(text, shown, spec, profile is not None)
        out[shown] = spec.check(value, shown) if profile is not None else value
    return out


def _grid_text_values(name: str, text: str, spec: ParamSpec, with_range: bool) -> tuple[float, ...]:
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3 or not all(p.strip() for p in parts):
            raise ParamError(
                f"--grid {name}={text}: use START:STOP:STEP (example: {name}=4:10:0.5)"
            )
        start, stop, step = (_parse_float(p, name, spec, with_range) for p in parts)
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
        values = grid_axis(start, stop, step)
    else:
        parts = text.split(",")
        if not all(p.strip() for p in parts):
            raise ParamError(f"--grid {name}={text}: empty value in list (example: {name}=4,6,8)")
        values = tuple(_parse_float(p.strip(), name, spec, with_range) for p in parts)
        if len(set(values)) != len(values):
            raise ParamError(f"--grid {name}={text}: a value is listed twice")
    return tuple(spec.check(v, name) for v in values) if with_range else values


def parse_grid(
    items: Sequence[str], profile: str | None = DEFAULT_PROFILE
) -> dict[str, tuple[float, ...]]:
    """``["NAME=START:STOP:STEP" | "NAME=V1,V2,..."]`` -> {user name: values}.

    START:STOP:STEP includes STOP when it lies on the step grid within a 1e-9 STEP
    tolerance (``4:10:0.5`` gives 13 values). Every value is range-checked (with
    ``profile=None``: later, by :func:`validate_grid`).
    """
    out: dict[str, tuple[float, ...]] = {}
    for shown, text, spec in _items(
        items, profile, "--grid", "LNDFW_AIRSPD_MAX=4:10:0.5", "gridded"
    ):
        out[shown] = _grid_text_values(shown, text, spec, profile is not None)
    return out
