"""Fuzz: the .params reader and the --grid / --set parsers never crash on arbitrary text.

Arbitrary input either gives a valid result or raises :class:`FwlandError` (which the CLI turns
into one line and exit code 2); anything else would be a traceback for the user (issue 6).
"""

from __future__ import annotations

import math
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fwland.core.errors import FwlandError
from fwland.core.grid import parse_assignments, parse_grid
from fwland.core.profiles import PROFILES
from fwland.io.paramsfile import parse_params_text, read_params_file
from tests.helpers import grid_item, params_line

PROFILE = st.sampled_from(sorted(PROFILES))


def _check_values(ps: object) -> None:
    assert isinstance(ps, dict)
    for values in ps.values():
        vals = values if isinstance(values, tuple) else (values,)
        assert vals and all(isinstance(v, float) and math.isfinite(v) for v in vals)


@settings(max_examples=300)
@given(st.lists(st.one_of(grid_item(), st.text(max_size=30)), max_size=4), PROFILE)
def test_grid_parser_never_crashes(items: list[str], profile: str) -> None:
    try:
        grid = parse_grid(items, profile)
    except FwlandError:
        return
    _check_values(grid)


@settings(max_examples=200)
@given(st.lists(st.one_of(grid_item(), st.text(max_size=30)), max_size=4), PROFILE)
def test_set_parser_never_crashes(items: list[str], profile: str) -> None:
    try:
        values = parse_assignments(items, profile)
    except FwlandError:
        return
    _check_values(values)


@settings(max_examples=300)
@given(
    st.lists(st.one_of(params_line(), st.text(max_size=40), st.just("# comment")), max_size=8),
    st.sampled_from(["\n", "\r\n", "\r"]),
    PROFILE,
)
def test_params_text_never_crashes(lines: list[str], newline: str, profile: str) -> None:
    try:
        pf = parse_params_text(newline.join(lines), profile, "fuzz.params")
    except FwlandError as exc:
        assert "fuzz.params" in str(exc) or "line" in str(exc)
        return
    assert all(math.isfinite(v) for v in pf.values.values())


@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200))
def test_params_file_never_crashes(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "fuzz.params"
    path.write_bytes(data)
    try:
        pf = read_params_file(path)
    except FwlandError as exc:
        assert "fuzz.params" in str(exc)  # the message names the file
        return
    assert all(math.isfinite(v) for v in pf.values.values())
    names = {e.name for e in pf.entries}
    assert set(pf.unknown) <= names and {n.upper() for n in names} >= set(pf.values)
