"""``fwland detect`` through click's CliRunner, plus one real ``python -m fwland`` run."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from fwland.cli import cli
from fwland.core.params import make_params
from fwland.detector.model import OUTPUT_COLUMNS
from fwland.detector.reference import run_reference
from fwland.io.cyclecsv import read_inputs_csv, write_inputs_csv
from tests.helpers import cycles


def flight_csv(path: Path, n: int = 1500) -> Path:
    air = np.zeros(n)
    air[100:500] = 15.0
    write_inputs_csv(path, cycles(n, airspeed_m_s=air, vx_m_s=air * 0.9))
    return path


def invoke(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_detect_writes_spec_columns_one_row_per_input(tmp_path: Path) -> None:
    src, out = flight_csv(tmp_path / "in.csv"), tmp_path / "out.csv"
    code, stdout, stderr = invoke("detect", str(src), "-o", str(out))
    assert code == 0, stderr
    assert "1 takeoff(s), 1 landing(s), auto-disarm at 9.32 s" in stdout
    lines = out.read_text().splitlines()
    assert lines[0] == ",".join(OUTPUT_COLUMNS) and len(lines) == 1501
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    ref = run_reference(read_inputs_csv(src), make_params())
    np.testing.assert_array_equal(data[:, 1].astype(bool), ref.landed)
    np.testing.assert_array_equal(data[:, 8].astype(bool), ref.disarm)
    np.testing.assert_allclose(data[:, 5], ref.f_airspeed_m_s, rtol=1e-8)


def test_detect_is_byte_stable(tmp_path: Path) -> None:
    src = flight_csv(tmp_path / "in.csv", 300)
    invoke("detect", str(src), "-o", str(tmp_path / "a.csv"))
    invoke("detect", str(src), "-o", str(tmp_path / "b.csv"))
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


def test_detect_applies_profile_params_file_then_set(tmp_path: Path) -> None:
    src, out = flight_csv(tmp_path / "in.csv"), tmp_path / "out.csv"
    pfile = tmp_path / "v.params"
    pfile.write_text("1\t1\tCOM_DISARM_LAND\t-1\t9\n1\t1\tMC_ROLL_P\t6.5\t9\n")
    code, stdout, _ = invoke("detect", str(src), "-o", str(out), "--params", str(pfile))
    assert code == 0 and "auto-disarm" not in stdout
    code, stdout, _ = invoke(
        "detect", str(src), "-o", str(out), "--params", str(pfile), "--set", "COM_DISARM_LAND=1"
    )
    assert code == 0 and "auto-disarm at 8.32 s" in stdout
    code, stdout, stderr = invoke("detect", str(src), "-o", str(out), "--profile", "px4-1.8")
    assert code == 0 and "auto-disarm" not in stdout and "profile px4-1.8" in stdout
    assert "rows are at 100 Hz but px4-1.8 ran its detector at 50 Hz" in stderr


@pytest.mark.parametrize(
    ("content", "args", "message"),
    [
        ("t_s,armed\n0,1\n", (), "missing required column"),
        ("BAD", (), "missing required column"),
        (None, ("--set", "LNDFW_AIRSPD_MAX=99"), r"outside the px4-1.18 range \[2, 30\]"),
        (None, ("--set", "LNDFW_AIRSPED_MAX=5"), "closest: LNDFW_AIRSPD_MAX"),
        (None, ("--profile", "px4-9"), "valid profiles"),
        (None, ("--params", "/nonexistent.params"), "cannot read parameter file"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_no_output(
    tmp_path: Path, content: str | None, args: tuple[str, ...], message: str
) -> None:
    src = tmp_path / "in.csv"
    if content is None:
        flight_csv(src, 50)
    else:
        src.write_text(content)
    out = tmp_path / "out.csv"
    code, stdout, stderr = invoke("detect", str(src), "-o", str(out), *args)
    assert code == 2 and stdout == ""
    assert stderr.count("\n") == 1 and stderr.startswith("fwland: error: ")
    assert pytest.importorskip("re").search(message, stderr), stderr
    assert not out.exists() and not list(tmp_path.glob(".out*"))


def test_unparsable_value_and_time_order_name_row_and_column(tmp_path: Path) -> None:
    src = flight_csv(tmp_path / "in.csv", 20)
    lines = src.read_text().splitlines()
    cells = lines[5].split(",")
    cells[7] = "fast"
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join([*lines[:5], ",".join(cells), *lines[6:]]) + "\n")
    code, _, stderr = invoke("detect", str(bad), "-o", str(tmp_path / "o.csv"))
    assert code == 2 and "line 6, column airspeed_m_s: cannot parse 'fast'" in stderr
    swapped = tmp_path / "swapped.csv"
    swapped.write_text("\n".join([lines[0], lines[2], lines[1], *lines[3:]]) + "\n")
    code, _, stderr = invoke("detect", str(swapped), "-o", str(tmp_path / "o.csv"))
    assert code == 2 and "data row 2, column t_s: time must increase strictly" in stderr
    code, _, stderr = invoke("detect", str(tmp_path / "missing.csv"), "-o", "x.csv")
    assert code == 2 and "no such file" in stderr
    code, _, stderr = invoke("detect", str(src))
    assert code == 2 and "missing -o OUTPUT.csv" in stderr


def test_launch_parameters_are_noted_not_applied(tmp_path: Path) -> None:
    src = flight_csv(tmp_path / "in.csv", 100)
    code, _, stderr = invoke(
        "detect", str(src), "-o", str(tmp_path / "o.csv"), "--set", "FW_LAUN_DETCN_ON=1"
    )
    assert code == 0 and "launch_waiting input column" in stderr


def test_detect_help_has_an_example() -> None:
    code, stdout, _ = invoke("detect", "--help")
    assert code == 0 and "fwland detect cycles.csv -o out.csv" in stdout


def test_python_dash_m_fwland_detect(tmp_path: Path) -> None:
    src, out = flight_csv(tmp_path / "in.csv", 600), tmp_path / "out.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "fwland", "detect", str(src), "-o", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert out.read_text().splitlines()[0] == ",".join(OUTPUT_COLUMNS)
    proc = subprocess.run(
        [sys.executable, "-m", "fwland", "detect", str(src), "-o", str(out), "--set", "X=1"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2 and proc.stderr.startswith("fwland: error: unknown parameter")


def test_px4_main_refuses_a_file_without_attitude_and_runs_one_with_it(tmp_path: Path) -> None:
    src, out = flight_csv(tmp_path / "in.csv", 300), tmp_path / "out.csv"
    code, stdout, stderr = invoke("detect", str(src), "-o", str(out), "--profile", "px4-main")
    assert code == 2 and stdout == "" and stderr.count("\n") == 1
    assert "has no attitude, but px4-main needs it" in stderr and "q0, q1, q2, q3" in stderr
    assert not out.exists()
    n = 300
    air = np.zeros(n)
    air[100:200] = 15.0
    level = {"q0": 1.0, "q1": 0.0, "q2": 0.0, "q3": 0.0}
    write_inputs_csv(src, cycles(n, airspeed_m_s=air, vx_m_s=air * 0.9, **level))
    code, stdout, stderr = invoke("detect", str(src), "-o", str(out), "--profile", "px4-main")
    assert code == 0, stderr
    assert "1 takeoff(s)" in stdout and "(profile px4-main)" in stdout
