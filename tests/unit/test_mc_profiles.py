"""Multicopter profiles and parameters: one table, profiles as data, chosen from a version."""

from __future__ import annotations

import dataclasses
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

from fwland.core.errors import FwlandError, ParamError
from fwland.core.grid import grid_points, parse_grid
from fwland.core.params import format_table, make_params, param_specs
from fwland.core.profiles import PARAMETER_ROWS, PROFILES, get_profile
from fwland.core.profiles_mc import (
    MC_PROFILES,
    PX4_MC_1_16,
    find_profile,
    get_mc_profile,
    mc_profile_for_version,
)
from fwland.detector.mc_model import thresholds
from fwland.io.paramsfile import read_params_file, write_params_file


@pytest.mark.parametrize(
    ("version", "profile"),
    [
        ("v1.15.1", "px4-mc-1.16"),
        ("v1.14.0", "px4-mc-1.16"),
        ("1.17.0rc2", "px4-mc-1.16"),
        ("v1.16.1", "px4-mc-1.16"),
        ("v1.18.0", "px4-mc-1.18"),
        ("v1.19.0-alpha", "px4-mc-1.18"),
        ("v1.13.3", "px4-mc-1.13"),
        ("v1.12.3", "px4-mc-1.12"),
        ("v1.11.3", "px4-mc-1.11"),
        ("v1.10.2", "px4-mc-1.10"),
        ("v1.9.0", "px4-mc-1.10"),
        ("v1.8.2", "px4-mc-1.8"),
        ("v1.7.3", "px4-mc-1.8"),
        ("v1.6.5", "px4-mc-1.8"),
    ],
)
def test_profile_from_a_logs_version(version: str, profile: str) -> None:
    assert mc_profile_for_version(version).name == profile


def test_unreadable_version_is_an_error() -> None:
    with pytest.raises(FwlandError, match="cannot read a PX4 version from 'master'"):
        mc_profile_for_version("master")


def test_parameters_per_release() -> None:
    def names(p: str) -> set[str]:
        return set(param_specs(p))

    with_trig = {p for p in MC_PROFILES if "LNDMC_TRIG_TIME" in names(p)}
    assert with_trig == {"px4-mc-1.12", "px4-mc-1.13", "px4-mc-1.16"}
    assert {p for p in MC_PROFILES if "LNDMC_THR_RANGE" in names(p)} == {"px4-mc-1.8"}
    assert {p for p in MC_PROFILES if "LNDMC_LOW_T_THR" in names(p)} == {"px4-mc-1.10"}
    assert {p for p in MC_PROFILES if "LNDMC_FFALL_THR" in names(p)} == {
        "px4-mc-1.8",
        "px4-mc-1.10",
    }
    assert {p for p in MC_PROFILES if "MPC_USE_HTE" not in names(p)} == {
        "px4-mc-1.8",
        "px4-mc-1.10",
    }
    assert "MPC_LAND_CRWL" in names("px4-mc-1.16") and "MPC_LAND_CRWL" not in names("px4-mc-1.12")
    s16, s8 = param_specs("px4-mc-1.16"), param_specs("px4-mc-1.8")
    assert s16["LNDMC_Z_VEL_MAX"].default == 0.25 and s8["LNDMC_Z_VEL_MAX"].default == 0.5
    assert s16["LNDMC_TRIG_TIME"].range_text() == "[0.1, 10] s"
    assert s16["LNDMC_ROT_MAX"].unit == "deg/s" and s16["MPC_USE_HTE"].mav_type == 6
    assert s8["LNDMC_THR_RANGE"].range_text() == "[0.05, 0.5] norm"
    assert s16["COM_DISARM_PRFLT"].default == 10.0  # multicopters: 10 s
    assert param_specs("px4-1.18")["COM_DISARM_PRFLT"].default == -1.0  # fixed-wing unchanged
    # each parameter is declared once, in the one table
    assert PARAMETER_ROWS["COM_DISARM_LAND"].range_in("px4-mc-1.16") == (2.0, -math.inf, math.inf)
    assert PARAMETER_ROWS["LNDFW_AIRSPD_MAX"].range_in("px4-mc-1.16") is None


def test_parameter_errors_name_the_profile_and_the_fixed_stage_times() -> None:
    with pytest.raises(ParamError, match=r"fixed at 0.3/0.3/0.3 s there.*px4-mc-1.16"):
        make_params("px4-mc-1.18", {"LNDMC_TRIG_TIME": 2.0})
    with pytest.raises(ParamError, match=r"LNDMC_TRIG_TIME = 20 s is outside the px4-mc-1.16"):
        make_params("px4-mc-1.16", {"LNDMC_TRIG_TIME": 20.0})
    with pytest.raises(ParamError, match=r"exists in px4-1\.18"):
        make_params("px4-mc-1.16", {"LNDFW_AIRSPD_MAX": 5.0})
    with pytest.raises(FwlandError, match="it is a multicopter profile"):
        get_profile("px4-mc-1.16")
    with pytest.raises(FwlandError, match="that is a fixed-wing profile"):
        get_mc_profile("px4-1.18")
    assert find_profile("px4-1.8") is PROFILES["px4-1.8"]
    assert find_profile("px4-mc-1.8").vehicle == "multicopter"
    assert find_profile("px4-1.8").vehicle == "fixedwing"


def test_profiles_are_data_and_pickle() -> None:
    assert pickle.loads(pickle.dumps(PX4_MC_1_16)) == PX4_MC_1_16
    with pytest.raises(ValueError, match="is not one of"):
        dataclasses.replace(PX4_MC_1_16, widening="sometimes")
    with pytest.raises(ValueError, match="LNDMC_TRIG_TIME xor fixed"):
        dataclasses.replace(PX4_MC_1_16, fixed_stage_times_s=(0.3, 0.3, 0.3))
    for p in MC_PROFILES.values():
        assert p.sources  # every profile names what it was checked against
    table = format_table(make_params("px4-mc-1.13"))
    assert "unverified: DESCENT_TRAJECTORY_VZ_THRESHOLD" in table


def test_lndmc_z_vel_max_is_limited_at_load_like_px4() -> None:
    # v1.14+: min(MPC_LAND_CRWL, MPC_LAND_SPEED) / 1.2; default 0.3 / 1.2 = 0.25 (no change)
    assert thresholds(make_params("px4-mc-1.16", {"LNDMC_Z_VEL_MAX": 0.4})).z_vel_m_s == np.float32(
        np.float32(0.3) / np.float32(1.2)
    )
    assert thresholds(make_params("px4-mc-1.16", {"LNDMC_Z_VEL_MAX": 0.2})).z_vel_m_s == np.float32(
        0.2
    )
    # v1.11/v1.12: MPC_LAND_SPEED; v1.13: no limit
    p12 = make_params("px4-mc-1.12", {"LNDMC_Z_VEL_MAX": 0.9})
    assert thresholds(p12).z_vel_m_s == np.float32(0.7)
    assert thresholds(make_params("px4-mc-1.13", {"LNDMC_Z_VEL_MAX": 0.9})).z_vel_m_s == np.float32(
        0.9
    )


def test_params_files_and_grids_work_for_multicopter_profiles(tmp_path: Path) -> None:
    path = tmp_path / "mc.params"
    write_params_file(path, {"LNDMC_Z_VEL_MAX": 0.3, "MPC_USE_HTE": 0}, profile="px4-mc-1.16")
    back = read_params_file(path, "px4-mc-1.16")
    assert back.values["LNDMC_Z_VEL_MAX"] == 0.3 and back.values["MPC_USE_HTE"] == 0.0
    text = path.read_text()
    assert "\tMPC_USE_HTE\t0\t6" in text and "\tLNDMC_Z_VEL_MAX\t0.3\t9" in text
    grid = parse_grid(["LNDMC_Z_VEL_MAX=0.1:0.5:0.1", "LNDMC_ROT_MAX=10,20"], "px4-mc-1.16")
    points = grid_points(make_params("px4-mc-1.16"), grid)
    assert len(points) == 10 and {q.profile for q in points} == {"px4-mc-1.16"}


def test_docs_page_lists_every_profile_and_column() -> None:
    from fwland.detector.mc_inputs import MC_COLUMNS
    from fwland.detector.mc_model import MC_OUTPUT_COLUMNS

    text = (Path(__file__).resolve().parents[2] / "docs" / "multicopter.md").read_text()
    for name in (*MC_PROFILES, *MC_COLUMNS, *MC_OUTPUT_COLUMNS):
        assert name in text, name
