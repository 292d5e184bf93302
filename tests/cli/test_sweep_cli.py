"""``fwland sweep`` through click's runner: files, summary table, quiet mode."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from fwland.cli import cli

pytestmark = pytest.mark.jsbsim

ARGS = [
    "sweep",
    "--airframe",
    "zagi",
    "--scenario",
    "approach",
    "--runs",
    "1",
    "--jobs",
    "1",
    "--grid",
    "LNDFW_AIRSPD_MAX=4,8",
    "--grid",
    "lndfw_veli_max=2,8",
    "--seed",
    "5",
]


def test_sweep_writes_reports_and_prints_summary(tmp_path: Path) -> None:
    out = tmp_path / "rep"
    res = CliRunner().invoke(cli, [*ARGS, "-o", str(out)])
    assert res.exit_code == 0, res.output
    names = {p.name for p in out.iterdir()}
    # both airspeed paths by default, each with its own, unmistakably named .params file
    params = {"zagi_recommended_px4_airspeed.params", "zagi_recommended_kalman_airspeed.params"}
    assert {"zagi.csv", "zagi_runs.csv", "zagi.json", *params} <= names
    assert "zagi_recommended.params" not in names
    assert {"zagi_kalman_landing_delay_p95_s.png", "zagi_px4_false_landed_rate.png"} <= names
    px4 = (out / "zagi_recommended_px4_airspeed.params").read_text()
    kalman = (out / "zagi_recommended_kalman_airspeed.params").read_text()
    assert px4.startswith("# fwland recommendation for the px4 airspeed path")
    assert "NOT what stock PX4 runs" in kalman
    header = (out / "zagi.csv").read_text().splitlines()[0].split(",")
    assert "LNDFW_VELI_MAX" in header and "LNDFW_XYACC_MAX" not in header  # the user's name
    assert "recommended" in res.output and "PX4 default" in res.output
    assert "zagi/px4" in res.output and "zagi/kalman" in res.output


def test_quiet_prints_nothing(tmp_path: Path) -> None:
    res = CliRunner().invoke(cli, [*ARGS, "-o", str(tmp_path / "q"), "--quiet"])
    assert res.exit_code == 0 and res.output == ""


def test_help_has_an_example() -> None:
    res = CliRunner().invoke(cli, ["sweep", "--help"])
    assert res.exit_code == 0 and "fwland sweep --airframe zagi" in res.output


def test_sweep_runs_under_px4_main(tmp_path: Path) -> None:
    out = tmp_path / "main"
    res = CliRunner().invoke(cli, [*ARGS, "-o", str(out), "--profile", "px4-main", "--quiet"])
    assert res.exit_code == 0, res.output
    doc = json.loads((out / "zagi.json").read_text())
    assert doc["profile"] == "px4-main"
