"""``fwland detect --vehicle multicopter`` and ``fwland params`` with multicopter profiles."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from fwland.cli import cli
from fwland.core.params import make_params
from fwland.detector.mc_inputs import MC_COLUMNS
from fwland.detector.mc_model import MC_OUTPUT_COLUMNS
from fwland.detector.mc_reference import run_mc_reference
from fwland.io.mc_cyclecsv import read_mc_inputs_csv, write_mc_inputs_csv
from tests.unit.test_mc_detector import touchdown


def landing_csv(path: Path, n: int = 600) -> Path:
    write_mc_inputs_csv(path, touchdown(n=n))
    return path


def invoke(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_detect_multicopter_writes_the_columns_and_matches_the_reference(tmp_path: Path) -> None:
    src, out = landing_csv(tmp_path / "in.csv"), tmp_path / "out.csv"
    code, stdout, stderr = invoke(
        "detect", "--vehicle", "multicopter", str(src), "-o", str(out), "--profile", "px4-mc-1.16"
    )
    assert code == 0, stderr
    assert "1 takeoff(s), 1 landing(s), auto-disarm at 14.02 s (profile px4-mc-1.16)" in stdout
    lines = out.read_text().splitlines()
    assert lines[0] == ",".join(MC_OUTPUT_COLUMNS) and len(lines) == 601
    assert lines[1].startswith("10.000000,0,0,0,0,")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    ref = run_mc_reference(read_mc_inputs_csv(src), make_params("px4-mc-1.16"))
    for i, name in enumerate(MC_OUTPUT_COLUMNS[1:], start=1):
        np.testing.assert_allclose(data[:, i], getattr(ref, name).astype(float), err_msg=name)


def test_detect_multicopter_default_profile_params_and_set(tmp_path: Path) -> None:
    src, out = landing_csv(tmp_path / "in.csv"), tmp_path / "out.csv"
    code, stdout, _ = invoke("detect", "--vehicle", "multicopter", str(src), "-o", str(out))
    assert code == 0 and "(profile px4-mc-1.18)" in stdout and "auto-disarm at 13.90 s" in stdout
    pfile = tmp_path / "v.params"
    pfile.write_text("1\t1\tCOM_DISARM_LAND\t-1\t9\n1\t1\tMC_ROLL_P\t6.5\t9\n")
    args = ("detect", "--vehicle", "multicopter", str(src), "-o", str(out), "--params", str(pfile))
    code, stdout, _ = invoke(*args)
    assert code == 0 and "auto-disarm" not in stdout
    code, stdout, _ = invoke(*args, "--set", "COM_DISARM_LAND=1")
    assert code == 0 and "auto-disarm at 12.90 s" in stdout
    code, _, stderr = invoke(*args, "--profile", "px4-mc-1.8")
    assert code == 0 and "rows are at 100 Hz but px4-mc-1.8 ran its detector at 50 Hz" in stderr


def test_detect_multicopter_is_byte_stable(tmp_path: Path) -> None:
    src = landing_csv(tmp_path / "in.csv", 300)
    for name in ("a.csv", "b.csv"):
        invoke("detect", "--vehicle", "multicopter", str(src), "-o", str(tmp_path / name))
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


def test_optional_columns_get_their_defaults(tmp_path: Path) -> None:
    required = [c for c, (_t, req, _d) in MC_COLUMNS.items() if req]
    values = {"t_s": "0.01", "armed": "1", "thrust_norm": "0.05", "vz_m_s": "0.2"}
    values |= {"az_m_s2": "-9.81", "climb_rate_control": "1"}
    src = tmp_path / "min.csv"
    src.write_text(
        ",".join(required) + "\n" + ",".join(values.get(c, "0") for c in required) + "\n"
    )
    inputs = read_mc_inputs_csv(src)
    assert inputs.v_z_valid[0] and not inputs.hte_valid[0] and np.isnan(inputs.vz_sp_m_s[0])
    assert inputs.z_deriv_m_s[0] == 0.2  # z_deriv defaults to vz
    assert inputs.lpos_age_s[0] == 0.0 and not inputs.range_sensor[0]


@pytest.mark.parametrize(
    ("edit", "args", "message"),
    [
        (lambda t: "t_s,armed\n0,1\n", (), "missing required column(s) thrust_norm"),
        (lambda t: _set(t, 2, "thrust_norm", "fast"), (), "line 3, column thrust_norm: cannot"),
        (lambda t: _set(t, 2, "armed", "2"), (), "data row 2, column armed: 2 is not 0 or 1"),
        (lambda t: _set(t, 3, "t_s", "10.0"), (), "data row 3, column t_s: time must increase"),
        (lambda t: _set(t, 1, "t_s", "-1"), (), "t_s: -1.000000 is negative"),
        (lambda t: _set(t, 2, "hte_age_s", "-0.5"), (), "column hte_age_s: -0.5 is not an age"),
        (lambda t: _set(t, 2, "hte_age_s", "nan"), (), "column hte_age_s: nan/inf not allowed"),
        (None, ("--set", "LNDMC_Z_VEL_MAX=abc"), "'abc' is not a number"),
        (None, ("--set", "LNDMC_TRIG_TIME=2"), "fixed at 0.3/0.3/0.3 s there"),
        (None, ("--profile", "px4-1.18"), "that is a fixed-wing profile"),
        (None, ("--params", "/nonexistent.params"), "cannot read parameter file"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_no_output(
    tmp_path: Path, edit: object, args: tuple[str, ...], message: str
) -> None:
    src, out = landing_csv(tmp_path / "in.csv", 20), tmp_path / "out.csv"
    if callable(edit):
        src.write_text(edit(src.read_text()))
    code, stdout, stderr = invoke(
        "detect", "--vehicle", "multicopter", str(src), "-o", str(out), *args
    )
    assert code == 2 and stdout == "" and stderr.count("\n") == 1, stderr
    assert stderr.startswith("fwland: error: ") and message in stderr
    assert not out.exists()


def _set(text: str, row: int, column: str, value: str) -> str:
    """``text`` with data row ``row`` (from 1), ``column`` set to ``value``."""
    lines = text.splitlines()
    names = lines[0].split(",")
    cells = lines[row].split(",")
    cells[names.index(column)] = value
    lines[row] = ",".join(cells)
    return "\n".join(lines) + "\n"


def test_multicopter_profile_without_vehicle_is_explained(tmp_path: Path) -> None:
    src, out = landing_csv(tmp_path / "in.csv", 20), tmp_path / "out.csv"
    code, _, stderr = invoke("detect", str(src), "-o", str(out), "--profile", "px4-mc-1.16")
    assert code == 2 and "it is a multicopter profile" in stderr and not out.exists()


def test_help_documents_the_columns() -> None:
    code, stdout, _ = invoke("detect", "--help")
    assert code == 0
    for name in (*MC_COLUMNS, *MC_OUTPUT_COLUMNS):
        assert name in stdout


def test_params_lists_a_multicopter_profile(tmp_path: Path) -> None:
    code, stdout, _ = invoke("params", "--profile", "px4-mc-1.8")
    assert code == 0 and "profile px4-mc-1.8" in stdout and "LNDMC_THR_RANGE" in stdout
    assert "stage times fixed at 0.35/0.25/0.3 s" in stdout and "unverified:" in stdout
    out = tmp_path / "mc.params"
    code, stdout, _ = invoke(
        "params", "--profile", "px4-mc-1.16", "--set", "LNDMC_Z_VEL_MAX=0.2", "-o", str(out)
    )
    assert code == 0 and "\tLNDMC_Z_VEL_MAX\t0.2\t9" in out.read_text()
