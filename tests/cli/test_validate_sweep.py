"""Each bad `fwland sweep` input: one clear line, exit code 2, no traceback, no files (issue 6)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from click.testing import CliRunner

from fwland.cli import cli

BAD_PARAMS = "# QGC\n1\t1\tLNDFW_AIRSPD_MAX\t8.0\t9\n1\t1\tLNDFW_VELI_MAX four\t9\n"

CASES: list[tuple[str, list[str], str]] = [
    (
        "airframe",
        ["--airframe", "zagii"],
        r"--airframe .zagii.: unknown airframe; did you mean .zagi.",
    ),
    ("scenario", ["--scenario", "aproach"], r"--scenario 'aproach'.*approach"),
    ("sensor", ["--sensor", "ms4252"], r"ms4252.*ms4525"),
    (
        "param name",
        ["--grid", "LNDFW_AIRSPD_MAXX=4:8:1"],
        r"LNDFW_AIRSPD_MAXX.*closest: LNDFW_AIRSPD_MAX",
    ),
    ("set name", ["--set", "LNDFW_VELI_MAXX=4"], r"closest: LNDFW_VELI_MAX"),
    ("out of range", ["--set", "LNDFW_AIRSPD_MAX=1000"], r"LNDFW_AIRSPD_MAX.*1000.*m/s"),
    ("grid out of range", ["--grid", "LNDFW_VELI_MAX=-1,4"], r"LNDFW_VELI_MAX"),
    ("malformed grid", ["--grid", "LNDFW_AIRSPD_MAX=4:10"], r"START:STOP:STEP"),
    ("malformed grid 2", ["--grid", "LNDFW_AIRSPD_MAX"], r"NAME=VALUE|START:STOP:STEP"),
    ("not a number", ["--grid", "LNDFW_AIRSPD_MAX=4:x:1"], r"'x' is not a number"),
    ("empty grid", ["--grid", "LNDFW_AIRSPD_MAX=10:4:1"], r"STOP >= START"),
    ("runs", ["--runs", "0"], r"--runs 0"),
    ("jobs", ["--jobs", "0"], r"--jobs 0"),
    ("scheduler without dask", ["--scheduler", "tcp://h:8786"], r"needs --executor dask"),
    ("profile", ["--profile", "px4-1.9"], r"px4-1.9"),
    ("resume nothing", ["--resume"], r"no interrupted sweep"),
    ("scheduler", ["--executor", "dask", "--scheduler", "tcp://"], r"not a scheduler address"),
    ("seed", ["--seed", "-3"], r"--seed -3"),
]


def _invoke(args: list[str], tmp_path: Path) -> tuple[int, str]:
    result = CliRunner().invoke(cli, ["sweep", "--quiet", *args], catch_exceptions=False)
    return result.exit_code, result.output


@pytest.mark.parametrize(("what", "args", "message"), CASES, ids=[c[0] for c in CASES])
def test_bad_input_exit_2_one_line_no_files(
    what: str, args: list[str], message: str, tmp_path: Path
) -> None:
    out = tmp_path / "reports"
    code, text = _invoke([*args, "-o", str(out)], tmp_path)
    assert code == 2, text
    lines = [line for line in text.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("fwland: error: "), text
    assert "Traceback" not in text
    import re

    assert re.search(message, lines[0]), lines[0]
    assert not out.exists()
    assert os.listdir(tmp_path) == []


def test_malformed_params_line_gives_the_line_number(tmp_path: Path) -> None:
    params = tmp_path / "vehicle.params"
    params.write_text(BAD_PARAMS)
    out = tmp_path / "reports"
    code, text = _invoke(["--params", str(params), "-o", str(out)], tmp_path)
    assert code == 2 and "vehicle.params line 3" in text, text
    assert os.listdir(tmp_path) == ["vehicle.params"]


def test_missing_params_file(tmp_path: Path) -> None:
    code, text = _invoke(
        ["--params", str(tmp_path / "nope.params"), "-o", str(tmp_path / "o")], tmp_path
    )
    assert code == 2 and "nope.params" in text, text
    assert os.listdir(tmp_path) == []


def test_unwritable_output_dir(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    code, text = _invoke(["-o", str(tmp_path / "file" / "reports")], tmp_path)
    assert code == 2 and "file" in text and "directory" in text, text
    assert os.listdir(tmp_path) == ["file"]
