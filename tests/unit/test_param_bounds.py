"""Every time parameter has an upper bound, in every command that reads parameters (issue 15
finding 3).

PX4's bounds where PX4 has them (FW_LAUN_AC_T [0, 5] s, FW_LAUN_MOT_DEL [0, 10] s,
launchdetection_params.yaml @6ffdc936; v1.8's COM_DISARM_LAND [-1, 20] s); where PX4 has none
(LNDFW_TRIG_TIME max, COM_DISARM_LAND and COM_DISARM_PRFLT from v1.9 on, commander_params.yaml
@2998ef22), fwland's own +-86400 s, said to be fwland's in the message and the table.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from fwland.cli import cli
from fwland.core.errors import FwlandError, ParamError
from fwland.core.params import make_params, param_specs
from fwland.core.profiles import FWLAND_TIME_LIMIT_S, INF, PARAMETERS, PROFILES, ParamRow
from fwland.detector.fast import run_fast
from fwland.detector.reference import run_reference
from fwland.io.cyclecsv import write_inputs_csv
from fwland.logs.replay import log_params
from fwland.logs.topics import LogMeta
from fwland.study.plan import SweepConfig, plan_sweep
from tests.helpers import cycles

ABSURD = "LNDFW_TRIG_TIME=1e13"


def invoke(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.stdout, result.stderr


def assert_refused(code: int, stderr: str) -> None:
    assert code == 2, stderr
    assert stderr.count("\n") == 1 and stderr.startswith("fwland: error: "), stderr
    assert "LNDFW_TRIG_TIME = 1e+13 s is outside the px4-1.18 range [0.1, 86400*] s" in stderr
    assert "PX4 sets no such bound; 86400 s is fwland's own limit" in stderr


def test_every_time_parameter_of_every_profile_has_a_finite_bound() -> None:
    for profile in PROFILES:
        for spec in param_specs(profile).values():
            if spec.unit == "s":
                assert spec.min >= -FWLAND_TIME_LIMIT_S and spec.max <= FWLAND_TIME_LIMIT_S
                assert math.isfinite(spec.max), (profile, spec.name)


def test_px4_bounds_where_px4_has_them_fwland_s_own_elsewhere() -> None:
    s18, s8, s11 = (param_specs(p) for p in ("px4-1.18", "px4-1.8", "px4-1.11"))
    assert (s18["FW_LAUN_AC_T"].max, s18["FW_LAUN_AC_T"].max_own) == (5.0, False)
    assert (s18["FW_LAUN_MOT_DEL"].max, s18["FW_LAUN_MOT_DEL"].max_own) == (10.0, False)
    trig = s18["LNDFW_TRIG_TIME"]
    assert (trig.min, trig.max, trig.min_own, trig.max_own) == (0.1, 86400.0, False, True)
    for specs in (s18, s11):  # no min/max in PX4 (commander_params.yaml @2998ef22)
        for name in ("COM_DISARM_LAND", "COM_DISARM_PRFLT"):
            s = specs[name]
            assert (s.min, s.max, s.min_own, s.max_own) == (-86400.0, 86400.0, True, True)
    land8 = s8["COM_DISARM_LAND"]  # v1.8: @min -1 @max 20
    assert (land8.min, land8.max, land8.max_own) == (-1.0, 20.0, False)
    assert make_params("px4-1.18", {"COM_DISARM_LAND": 60.0})["COM_DISARM_LAND"] == 60.0
    assert make_params("px4-1.18", {"COM_DISARM_PRFLT": 600.0})["COM_DISARM_PRFLT"] == 600.0


def test_the_bound_is_a_property_of_the_table() -> None:
    """A row added later (e.g. a multicopter trigger time) inherits the rule with no code."""
    no_max = ParamRow("LNDMC_TRIG_TIME", "s", 9, ((1.0, 0.1, INF), None, None), "made up")
    px4_max = ParamRow("LNDMC_TRIG_TIME", "s", 9, ((1.0, 0.1, 10.0), None, None), "made up")
    speed = ParamRow("LNDMC_XY_VEL_MAX", "m/s", 9, ((1.5, 0.0, INF), None, None), "made up")
    assert no_max.bounds((1.0, 0.1, INF)).max == FWLAND_TIME_LIMIT_S
    assert no_max.bounds((1.0, 0.1, INF)).max_own
    assert px4_max.bounds((1.0, 0.1, 10.0)).max == 10.0
    assert not px4_max.bounds((1.0, 0.1, 10.0)).max_own
    assert speed.bounds((1.5, 0.0, INF)).max == INF  # only time parameters
    assert all(r.is_time == (r.unit == "s") for r in PARAMETERS)


def test_params_detect_and_params_files_refuse_an_absurd_time(tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    write_inputs_csv(src, cycles(300))
    out = tmp_path / "out.csv"
    assert_refused(*invoke("params", "--set", ABSURD)[::2])
    assert_refused(*invoke("detect", str(src), "-o", str(out), "--set", ABSURD)[::2])
    pfile = tmp_path / "v.params"
    pfile.write_text("1\t1\tLNDFW_TRIG_TIME\t1e13\t9\n")
    code, _, stderr = invoke("detect", str(src), "-o", str(out), "--params", str(pfile))
    assert_refused(code, stderr)
    assert "v.params line 1" in stderr and not out.exists()
    code, _, stderr = invoke("params", "--params", str(pfile))
    assert_refused(code, stderr)


def test_sweep_refuses_an_absurd_time_before_any_flight(tmp_path: Path) -> None:
    out = tmp_path / "reports"
    for args in (["--set", ABSURD], ["--grid", "LNDFW_TRIG_TIME=1,1e13"]):
        code, _, stderr = invoke("sweep", "--quiet", "--runs", "1", *args, "-o", str(out))
        assert_refused(code, stderr)
        assert not out.exists()
    with pytest.raises(FwlandError, match="fwland's own limit"):
        plan_sweep(SweepConfig(set_values={"COM_DISARM_LAND": 1e13}, output_dir=str(out)))


def test_replay_reports_a_log_with_an_absurd_time_clearly() -> None:
    meta = LogMeta("x.ulg", (1, 15, 0), "v1.15.0", "hw", "fixed wing", 60.0,
                   {"LNDFW_TRIG_TIME": 1e13, "LNDFW_AIRSPD_MAX": 8.0})  # fmt: skip
    with pytest.raises(FwlandError) as info:
        log_params(meta, PROFILES["px4-1.18"], {})
    text = str(info.value)
    assert text.startswith("the log's parameters do not fit px4-1.18: LNDFW_TRIG_TIME = 1e+13 s")
    assert "fwland's own limit" in text
    params, _, _ = log_params(meta, PROFILES["px4-1.18"], {"LNDFW_TRIG_TIME": 2.0})
    assert params["LNDFW_TRIG_TIME"] == 2.0  # --set overrides the log's value


def test_a_value_beyond_float32_is_refused() -> None:
    with pytest.raises(ParamError, match="does not fit a float32"):
        make_params("px4-1.18", {"LNDFW_ROT_MAX": 1e39})
    with pytest.raises(ParamError, match="does not fit a float32"):
        make_params("px4-1.18", {"FW_LAUN_AC_THLD": 4e38})


@pytest.mark.parametrize("limit", [FWLAND_TIME_LIMIT_S, -FWLAND_TIME_LIMIT_S])
def test_the_detector_runs_at_the_limits(limit: float) -> None:
    n = 400
    air = np.zeros(n)
    air[50:150] = 15.0
    inputs = cycles(n, airspeed_m_s=air, vx_m_s=air)
    values = {"COM_DISARM_LAND": limit, "COM_DISARM_PRFLT": limit}
    if limit > 0:
        values["LNDFW_TRIG_TIME"] = limit
    params = make_params("px4-1.18", values)
    ref, fast = run_reference(inputs, params), run_fast(inputs, params)
    np.testing.assert_array_equal(ref.landed, fast.landed)
    np.testing.assert_array_equal(ref.disarm, fast.disarm)
    assert not ref.disarm.any()
