"""``fwland replay`` on the bundled multicopter logs: the printed comparison, the files, the
cycle CSV read back by ``fwland detect --vehicle multicopter``, the what-if grid, and the
errors (one line, exit 2)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from fwland.cli import cli
from tests.cli.test_replay_cli import assert_one_line_error, run
from tests.helpers import real_log

V1161 = real_log("mc_quad_v1.16.1.ulg")
SITL = real_log("mc_quad_sitl_v1.15.0.ulg")
FW_GRID_COLUMNS = [
    "takeoffs_s", "landings_s", "first_takeoff_s", "takeoff_cause", "takeoff_diff_s",
    "false_landed_n", "false_landed_s", "false_landed_intervals", "disarm_s", "disarm_in_air",
]  # fmt: skip


def _columns(path: Path) -> dict[str, np.ndarray]:
    with path.open() as fh:
        rows = list(csv.reader(fh))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def test_replay_prints_every_stage_and_writes_all_files(tmp_path: Path) -> None:
    code, out, err = run("replay", str(V1161), "-o", str(tmp_path / "r"))
    assert code == 0, err
    assert "vehicle:  multicopter (from vehicle_status.vehicle_type = 1" in out
    assert "profile:  px4-mc-1.16 (v1.16.1-rc (PX4 v1.14 - v1.17)), 100 Hz" in out
    assert (
        "MPC_LAND_SPEED=0.6 (log)" in out and "start:    stages from vehicle_land_detected" in out
    )
    stage_rows = [
        ln for ln in out.splitlines() if ln.startswith(("  ground_", "  maybe_", "  landed"))
    ]
    assert len(stage_rows) == 8 and all(" ok " in ln for ln in stage_rows)
    assert "result:   agrees: 8/8 logged stage transitions reproduced within 0.3 s, 0 extra" in out
    assert "re-run:   fwland detect --vehicle multicopter " in out
    names = sorted(p.name for p in (tmp_path / "r").iterdir())
    assert names == ["detector_inputs.csv", "replay.csv", "replay.json", "replay.params",
                     "replay.png"]  # fmt: skip
    assert (tmp_path / "r" / "replay.png").read_bytes()[:4] == b"\x89PNG"
    doc = json.loads((tmp_path / "r" / "replay.json").read_text())
    assert doc["detector"] == "multicopter" and doc["agrees"] is True
    assert doc["vehicle"]["kind"] == "multicopter" and doc["start"]["landed"] is True
    assert doc["start"]["armed_since_s"] < 0 and doc["substitutions"] == []
    assert len(doc["transitions"]) == 9  # 8 stage transitions and the (RC) disarm
    assert "PX4_FMU_V6C" in out


def test_the_cycle_csv_reproduces_the_replay_with_fwland_detect(tmp_path: Path) -> None:
    code, _, err = run("replay", str(V1161), "-o", str(tmp_path), "--no-plot")
    assert code == 0, err
    code, _, err = run(
        "detect", "--vehicle", "multicopter", str(tmp_path / "detector_inputs.csv"),
        "--profile", "px4-mc-1.16", "--params", str(tmp_path / "replay.params"),
        "-o", str(tmp_path / "detect.csv"),
    )  # fmt: skip
    assert code == 0, err
    detect, replay = _columns(tmp_path / "detect.csv"), _columns(tmp_path / "replay.csv")
    np.testing.assert_allclose(detect["t_s"], replay["t_boot_s"], atol=1e-6)
    for stage in ("ground_contact", "maybe_landed", "landed", "disarm"):
        np.testing.assert_array_equal(detect[stage], replay[stage], stage)
    # and the replay follows the log: every logged stage sample agrees within the tolerance
    assert np.isnan(replay["logged_landed"]).sum() == 0


def test_what_if_grid_over_lndmc_and_mpc_thr(tmp_path: Path) -> None:
    code, out, err = run(
        "replay", str(SITL), "-o", str(tmp_path), "--no-plot",
        "--grid", "LNDMC_Z_VEL_MAX=0.15,0.25", "--grid", "MPC_THR_HOVER=0.4,0.5",
    )  # fmt: skip
    assert code == 0, err
    assert "what-if:  4 grid points (grid.csv)" in out
    with (tmp_path / "grid.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["LNDMC_Z_VEL_MAX", "MPC_THR_HOVER", *FW_GRID_COLUMNS]
    by = {(r["LNDMC_Z_VEL_MAX"], r["MPC_THR_HOVER"]): r for r in rows}
    base = by[("0.25", "0.5")]  # the log's values: the replay's own transitions
    doc = json.loads((tmp_path / "replay.json").read_text())
    landed = [x for x in doc["transitions"] if x["stage"] == "landed"]
    assert float(base["first_takeoff_s"]) == landed[0]["replay_s"]
    assert float(base["landings_s"]) == landed[1]["replay_s"]
    assert base["takeoff_cause"] == "minimal thrust" and int(base["false_landed_n"]) == 0
    assert float(base["disarm_s"]) == doc["transitions"][-1]["replay_s"]
    # a tighter vertical threshold lands later (the biased vz / z_deriv decay slower than 0.15)
    assert float(by[("0.15", "0.5")]["landings_s"]) > float(base["landings_s"])


def test_grid_matches_the_replay_point_by_point() -> None:
    from fwland.logs.dispatch import replay_log
    from fwland.logs.mc_replay import McReplayResult

    res = replay_log(SITL, grid={"LNDMC_ROT_MAX": (10.0, 20.0, 40.0)})
    assert isinstance(res, McReplayResult) and len(res.grid_rows) == 3
    (mid,) = [r for r in res.grid_rows if r["LNDMC_ROT_MAX"] == 20.0]
    landed = [m for m in res.matches if m.stage == "landed"]
    assert mid["first_takeoff_s"] == landed[0].replay_s


def test_multicopter_errors_are_one_line_exit_2(tmp_path: Path) -> None:
    code, _, err = run("replay", str(V1161), "-o", str(tmp_path), "--set", "LNDFW_AIRSPD_MAX=5")
    assert_one_line_error(code, err, "LNDFW_AIRSPD_MAX")
    code, _, err = run("replay", str(V1161), "-o", str(tmp_path), "--vehicle", "fixed-wing")
    assert_one_line_error(code, err, "PX4 runs the multicopter land detector on it")
    code, _, err = run("replay", str(V1161), "-o", str(tmp_path), "--profile", "px4-1.18")
    assert_one_line_error(code, err, "not the fixed-wing one")
    code, _, err = run("replay", str(V1161), "-o", str(tmp_path), "--set", "LNDMC_ROT_MAX=x")
    assert_one_line_error(code, err, "LNDMC_ROT_MAX")
    assert cli is not None
