"""Real (small) sweeps: golden bytes, --jobs independence, monotonicity in the thresholds."""

from __future__ import annotations

import csv
import itertools
import json
import math
from collections import defaultdict
from pathlib import Path

import pytest

from fwland.core.grid import parse_grid
from fwland.study.plan import SweepConfig
from fwland.study.sweep import run_sweep
from tests.helpers import sweep_config_kwargs

pytestmark = pytest.mark.jsbsim

GOLDEN = Path(__file__).resolve().parents[1] / "golden" / "sweep_tiny"
SMALL = {
    "airframes": ("skywalker_x8", "aerosonde"),
    "runs": 2,
    "grid": parse_grid(["LNDFW_AIRSPD_MAX=2:14:3", "LNDFW_VELI_MAX=2:14:3"]),
    "seed": 3,
}


def _golden_config(out: Path) -> SweepConfig:
    kw = sweep_config_kwargs(json.loads((GOLDEN / "config.json").read_text()))
    return SweepConfig(**kw, output_dir=str(out))


def test_golden_tiny_sweep_csv_byte_for_byte(tmp_path: Path) -> None:
    result = run_sweep(_golden_config(tmp_path))
    csvs = sorted(f.name for f in result.files if f.suffix == ".csv")
    assert csvs == sorted(p.name for p in GOLDEN.glob("*.csv")), "regen: scripts/regen_golden.py"
    for name in csvs:
        got, want = (tmp_path / name).read_bytes(), (GOLDEN / name).read_bytes()
        assert got == want, f"{name} differs from the golden file (scripts/regen_golden.py)"


@pytest.fixture(scope="module")
def small_sweeps(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    one = tmp_path_factory.mktemp("jobs1")
    two = tmp_path_factory.mktemp("jobs2")
    for jobs, out in ((1, one), (2, two)):
        result = run_sweep(SweepConfig(**SMALL, jobs=jobs, output_dir=str(out)))  # type: ignore[arg-type]
        assert result.n_failed == 0, result.failures
    return one, two


def test_jobs1_and_jobs2_give_byte_identical_reports(small_sweeps: tuple[Path, Path]) -> None:
    one, two = small_sweeps
    names = sorted(p.name for p in one.iterdir() if p.suffix in (".csv", ".params", ".png"))
    assert names == sorted(p.name for p in two.iterdir() if p.suffix in (".csv", ".params", ".png"))
    assert any(n.endswith("_runs.csv") for n in names)
    for name in names:
        assert (one / name).read_bytes() == (two / name).read_bytes(), name


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _monotone(values: list[float], increasing: bool) -> bool:
    """Non-decreasing (non-increasing) along the line. No nan may hide in it: a statistic is nan
    only over no runs at all, and then for the whole line (the caller checks there were none)."""
    if any(math.isnan(v) for v in values):
        return False
    return all((b >= a) if increasing else (b <= a) for a, b in itertools.pairwise(values))


@pytest.mark.parametrize("airframe", SMALL["airframes"])
def test_false_landed_rises_and_p95_delay_falls_with_thresholds(
    small_sweeps: tuple[Path, Path], airframe: str
) -> None:
    rows = [r for r in _rows(small_sweeps[0] / f"{airframe}.csv") if r["point"] == "grid"]
    names = ("LNDFW_AIRSPD_MAX", "LNDFW_VELI_MAX")
    checked = {"false_landed_rate": 0, "landing_delay_p95_s": 0}
    for axis, other in ((0, 1), (1, 0)):
        lines: dict[tuple[str, str, str], list[dict[str, str]]] = defaultdict(list)
        for r in rows:
            lines[(r["airspeed_path"], r["scenario"], r[names[other]])].append(r)
        for key, line in lines.items():
            line.sort(key=lambda r: float(r[names[axis]]))
            fl = [float(r["false_landed_rate"]) for r in line]
            assert _monotone(fl, increasing=True), (names[axis], key, fl)
            checked["false_landed_rate"] += 1
            p95 = [float(r["landing_delay_p95_s"]) for r in line]
            if all(int(r["touchdown_runs_n"]) == 0 for r in line):  # e.g. loiter: no landings
                assert all(math.isnan(v) for v in p95), (key, p95)
                continue
            assert _monotone(p95, increasing=False), (names[axis], key, p95)
            checked["landing_delay_p95_s"] += 1
    assert checked["false_landed_rate"] >= 8 and checked["landing_delay_p95_s"] >= 4, checked


def test_sidecar_names_rule_versions_and_recommendation(small_sweeps: tuple[Path, Path]) -> None:
    meta = json.loads((small_sweeps[0] / "skywalker_x8.json").read_text())
    assert meta["profile"] == "px4-1.18" and meta["seed"] == 3
    assert {"fwland", "jsbsim", "numpy"} <= set(meta["versions"])
    rec = meta["recommendation"][0]
    assert "zero observed false disarms" in rec["rule"]
    assert set(rec["recommended"]["values"]) == {"LNDFW_AIRSPD_MAX", "LNDFW_VELI_MAX"}
    assert meta["recommended_params_files"][rec["airspeed_path"]].endswith("_airspeed.params")
    name = meta["recommended_params_files"][rec["airspeed_path"]]
    params = (small_sweeps[0] / name).read_text().splitlines()
    data = [line.split("\t") for line in params if line and not line.startswith("#")]
    assert {d[2] for d in data} >= {"LNDFW_AIRSPD_MAX", "LNDFW_XYACC_MAX"}  # firmware names
    assert all(len(d) == 5 and d[:2] == ["1", "1"] for d in data)
