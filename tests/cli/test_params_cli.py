"""``fwland params``: the table and .params writing, through click's CliRunner."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from fwland.cli import cli
from fwland.io.paramsfile import read_params_file


def invoke(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_params_table_per_profile() -> None:
    code, out, _ = invoke("params")
    assert code == 0 and "profile px4-1.18" in out
    assert "LNDFW_XYACC_MAX (alias LNDFW_VELI_MAX)" in out and "[2, 30] m/s^2" in out
    code, out, _ = invoke("params", "--profile", "px4-1.8")
    assert code == 0 and "LNDFW_VELI_MAX (alias LNDFW_XYACC_MAX)" in out
    assert "LNDFW_TRIG_TIME" not in out.split("\n", 2)[2] and "fixed at 2 s" in out


def test_params_set_shows_value_and_writes_file(tmp_path: Path) -> None:
    code, out, _ = invoke("params", "--set", "LNDFW_VELI_MAX=4")
    assert code == 0 and any(
        line.startswith("LNDFW_XYACC_MAX") and line.split()[3] == "4" for line in out.splitlines()
    )
    dst = tmp_path / "fw.params"
    code, out, _ = invoke("params", "--set", "LNDFW_AIRSPD_MAX=8", "-o", str(dst))
    assert code == 0 and "wrote" in out
    pf = read_params_file(dst)
    assert pf.values["LNDFW_AIRSPD_MAX"] == 8.0 and pf.vehicle_id == 1
    assert len(pf.entries) == 13  # every px4-1.18 parameter


def test_params_keeps_unrelated_lines_of_input(tmp_path: Path) -> None:
    src, dst = tmp_path / "in.params", tmp_path / "out.params"
    src.write_text("# QGC\n3\t1\tMC_ROLL_P\t6.5\t9\n3\t1\tLNDFW_AIRSPD_MAX\t8\t9\n")
    code, _, err = invoke(
        "params",
        "--params",
        str(src),
        "--set",
        "LNDFW_AIRSPD_MAX=7",
        "--set",
        "COM_DISARM_LAND=-1",
        "-o",
        str(dst),
    )
    assert code == 0 and "MC_ROLL_P" in err  # reported, not fatal
    assert dst.read_text().splitlines() == [
        "# QGC",
        "3\t1\tMC_ROLL_P\t6.5\t9",
        "3\t1\tLNDFW_AIRSPD_MAX\t7\t9",
        "3\t1\tCOM_DISARM_LAND\t-1\t9",  # appended with the file's vehicle id
    ]


def test_params_errors_are_one_line_exit_2(tmp_path: Path) -> None:
    dst = tmp_path / "o.params"
    for args, message in (
        (("--set", "LNDFW_AIRSPD_MAX=1"), "outside the px4-1.18 range [2, 30] m/s"),
        (("--set", "LNDFW_TRIG_TIME=3", "--profile", "px4-1.8"), "fixed at 2 s"),
        (("--profile", "px4-0"), "valid profiles"),
    ):
        code, out, err = invoke("params", *args, "-o", str(dst))
        assert code == 2 and out == "" and err.count("\n") == 1 and message in err
        assert not dst.exists()
    bad = tmp_path / "bad.params"
    bad.write_text("1 1 LNDFW_AIRSPD_MAX 8 9\n")
    code, _, err = invoke("params", "--params", str(bad))
    assert code == 2 and "bad.params line 1: expected 5 TAB-separated fields" in err


def test_params_help_has_examples() -> None:
    code, out, _ = invoke("params", "--help")
    assert code == 0 and "fwland params --set LNDFW_AIRSPD_MAX=8 -o fw.params" in out


def test_list_profiles() -> None:
    code, out, _ = invoke("params", "--list-profiles")
    lines = out.splitlines()
    names = [ln.split()[0] for ln in lines]
    assert code == 0 and names[:4] == ["px4-1.18", "px4-1.8", "px4-1.11", "px4-main"]
    mc = ["px4-mc-1.18", "px4-mc-1.16", "px4-mc-1.13", "px4-mc-1.12", "px4-mc-1.11"]
    assert names[4:] == [*mc, "px4-mc-1.10", "px4-mc-1.8"]
    assert "(default)" in lines[0] and "50 Hz" in lines[1]
    assert "PR #28216" in lines[3] and "needs the attitude" in lines[3]


def test_params_px4_main_has_the_px4_1_18_parameters() -> None:
    main = invoke("params", "--profile", "px4-main")
    old = invoke("params", "--profile", "px4-1.18")
    assert main[0] == 0 and old[0] == 0
    assert main[1].splitlines()[1:] == old[1].splitlines()[1:]  # same table, other header
    assert "RWTO_TKOFF" in main[1] and "profile px4-main: PX4 main" in main[1]
