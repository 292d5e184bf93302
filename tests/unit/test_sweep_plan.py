"""Sweep planning without JSBSim: default grid, PX4 default point, tasks, validation."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest

from fwland.core.errors import FwlandError
from fwland.core.grid import parse_grid
from fwland.core.trace import RunKey
from fwland.study.plan import SweepConfig, default_grid, plan_sweep


def test_default_grid_brackets_both_profiles_defaults() -> None:
    new = default_grid("px4-1.18")
    assert new["LNDFW_AIRSPD_MAX"][0] == 2.0 and new["LNDFW_AIRSPD_MAX"][-1] == 20.0
    assert 6.0 in new["LNDFW_AIRSPD_MAX"] and 8.0 in new["LNDFW_VELI_MAX"]
    old = default_grid("px4-1.8")  # AIRSPD_MAX [4, 20], VELI_MAX [2, 10] in px4-1.8
    assert old["LNDFW_AIRSPD_MAX"][0] == 4.0 and old["LNDFW_VELI_MAX"][-1] == 10.0
    assert 8.0 in old["LNDFW_AIRSPD_MAX"] and 8.0 in old["LNDFW_VELI_MAX"]


def test_px4_default_is_appended_when_off_grid(tmp_path: Path) -> None:
    cfg = SweepConfig(
        airframes=("zagi",),
        scenarios=("approach",),
        runs=2,
        grid=parse_grid(["LNDFW_AIRSPD_MAX=4,8", "lndfw_veli_max=2,8"]),
        output_dir=str(tmp_path / "o"),
    )
    plan = plan_sweep(cfg)
    assert plan.grid_names == ("LNDFW_AIRSPD_MAX", "LNDFW_VELI_MAX")
    assert plan.point_kinds == ("grid",) * 4 + ("px4_default",)
    assert plan.point_values[plan.default_index] == (6.0, 8.0)
    assert plan.points[1]["LNDFW_XYACC_MAX"] == 8.0  # the alias reaches the canonical name
    tasks = list(plan.tasks())
    assert [t.key for t in tasks] == ["zagi/approach/0", "zagi/approach/1"]
    assert pickle.loads(pickle.dumps(tasks[0])) == tasks[0]  # workers receive it pickled
    rest = plan.tasks(skip=frozenset({"zagi/approach/0"}))
    assert next(rest).run == RunKey("zagi", "approach", 0, 1)
    assert not (tmp_path / "o").exists()  # planning writes nothing


def test_default_on_grid_is_not_duplicated(tmp_path: Path) -> None:
    cfg = SweepConfig(airframes=("zagi",), runs=1, output_dir=str(tmp_path))
    plan = plan_sweep(cfg)
    assert "px4_default" not in plan.point_kinds
    assert plan.point_values[plan.default_index] == (6.0, 8.0)
    assert plan.n_grid == 19 * 13
    assert plan.scenarios["zagi"] == ("approach", "hand_launch", "loiter", "ground_wind")


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"runs": 0}, "--runs 0"),
        ({"airspeed_path": "both2"}, "airspeed path"),
        (
            {
                "grid": {"LNDFW_AIRSPD_MAX": (2.0, 3.0, 4.0)},
                "set_values": {"LNDFW_AIRSPD_MAX": 5.0},
            },
            "both in --grid and in --set",
        ),
        ({"airframes": ("aerosonde",), "scenarios": ("hand_launch",)}, "none of the airframes"),
        ({"scheduler": "tcp://h:1"}, "needs --executor dask"),
    ],
)
def test_bad_input_is_refused_before_any_work(
    tmp_path: Path, kw: dict[str, object], message: str
) -> None:
    with pytest.raises(FwlandError, match=message):
        plan_sweep(SweepConfig(output_dir=str(tmp_path / "x"), **kw))  # type: ignore[arg-type]
    assert not (tmp_path / "x").exists()
