"""Fuzz: the detector-cycle CSV reader (SPEC 9.1) never crashes on arbitrary text or bytes.

Arbitrary input either parses into valid :class:`DetectorInputs` or raises
:class:`FwlandError` (the CLI's one-line error, exit 2); never another exception (issue 6).
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from fwland.core.errors import FwlandError
from fwland.detector.inputs import COLUMNS, DetectorInputs
from fwland.io.cyclecsv import parse_inputs_csv, read_inputs_csv

NAMES = list(COLUMNS)
REQUIRED = [c for c, (_t, req, _d) in COLUMNS.items() if req]
BOOLS = {c for c, (t, _r, _d) in COLUMNS.items() if t is np.bool_}
CELL = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
    st.integers(-3, 3).map(str),
    st.sampled_from(
        ["", " ", "nan", "inf", "-inf", "1e999", "0x1", "1,5", '"1"', "#", "True", "١"]
    ),
    st.text(max_size=4),
)


@st.composite
def csv_text(draw: st.DrawFn) -> str:
    header = draw(
        st.one_of(
            st.permutations(NAMES).map(list),
            st.lists(st.one_of(st.sampled_from(NAMES), st.text(max_size=6)), max_size=12),
            st.just(REQUIRED),
        )
    )
    n_rows = draw(st.integers(0, 6))
    width = len(header)
    rows = []
    plausible = draw(st.floats(0.0, 1.0))
    for i in range(n_rows):
        if draw(st.floats(0.0, 1.0)) < plausible:  # increasing time, 0/1 flags, numbers
            cells = [
                f"{0.01 * i:.2f}"
                if name == "t_s"
                else draw(
                    st.sampled_from(["0", "1"] if name in BOOLS else ["0", "1", "0.5", "nan"])
                )
                for name in header
            ]
        else:
            cells = draw(st.lists(CELL, min_size=max(0, width - 1), max_size=width + 1))
        rows.append(",".join(cells))
    lines = [",".join(header), *rows]
    if draw(st.booleans()):
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(["", "# c", " "])))
    return draw(st.sampled_from(["\n", "\r\n"])).join(lines)


def _check(inputs: object) -> None:
    assert isinstance(inputs, DetectorInputs)
    t = np.asarray(inputs.t_s)
    assert t.size >= 1 and np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)


@settings(max_examples=400)
@given(csv_text())
@example(",".join(REQUIRED) + "\n# only a comment\n")
@example(",".join(REQUIRED) + "\n" + ",".join(["0"] * len(REQUIRED)) + "\n")
def test_structured_csv_never_crashes(text: str) -> None:
    try:
        inputs = parse_inputs_csv(text, "fuzz.csv")
    except FwlandError as exc:
        assert "fuzz.csv" in str(exc)
        return
    _check(inputs)


@settings(max_examples=200)
@given(st.text(max_size=200))
def test_arbitrary_text_never_crashes(text: str) -> None:
    with contextlib.suppress(FwlandError):
        _check(parse_inputs_csv(",".join(REQUIRED) + "\n" + text, "fuzz.csv"))
    with contextlib.suppress(FwlandError):
        _check(parse_inputs_csv(text, "fuzz.csv"))


@settings(max_examples=100, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200))
def test_arbitrary_bytes_never_crash(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "fuzz.csv"
    path.write_bytes(",".join(REQUIRED).encode() + b"\n" + data)
    with contextlib.suppress(FwlandError):
        _check(read_inputs_csv(path))
