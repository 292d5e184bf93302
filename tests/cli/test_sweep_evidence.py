"""The recommendation with its evidence through ``fwland sweep`` (docs/evidence.md): the rule
with ``--max-risk`` checked against the evidence table, and the JSON, the summary and the
``.params`` comment stating the same numbers."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner

from fwland.cli import cli

pytestmark = pytest.mark.jsbsim

GRID = ["--grid", "LNDFW_AIRSPD_MAX=4,8,12", "--grid", "LNDFW_VELI_MAX=2,8"]
BASE = ["sweep", "--airframe", "zagi", "--airspeed-path", "px4", "--jobs", "1", "--seed", "3"]


def _sweep(out: Path, *extra: str) -> tuple[str, dict[str, Any], list[dict[str, str]], str]:
    res = CliRunner().invoke(cli, [*BASE, *GRID, *extra, "-o", str(out)])
    assert res.exit_code == 0, res.output
    meta = json.loads((out / "zagi.json").read_text())
    with open(out / "zagi_evidence.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    params = (out / "zagi_recommended_px4_airspeed.params").read_text()
    return res.output, meta, rows, params


def _f(x: str) -> float:
    return float(x) if x not in ("", "nan") else math.nan


def _values(params: str) -> dict[str, float]:
    out = {}
    for line in params.splitlines():
        if line.startswith("#"):
            continue
        cells = line.split("\t")
        out[cells[2]] = float(cells[3])
    return out


def _nearest_bad(rows: list[dict[str, str]], chosen: int, names: list[str]) -> int | None:
    """Independently of fwland: the nearest grid point (range-normalised) with a bad event."""
    x = np.array([[float(r[n]) for n in names] for r in rows])
    span = np.ptp(x, axis=0)
    z = x / np.where(span > 0, span, 1.0)
    bad = [
        i
        for i, r in enumerate(rows)
        if any(_f(r.get(f"{e}_events_n", "") or "0") > 0 for e in
               ("false_disarm", "disarm_in_hand", "premature_takeoff"))
    ]  # fmt: skip
    if not bad:
        return None
    d = [float(np.sqrt(np.sum((z[i] - z[chosen]) ** 2))) for i in bad]
    return bad[int(np.argmin(d))]


def test_a_target_no_point_meets_says_so_and_how_many_flights(tmp_path: Path) -> None:
    out, meta, rows, params = _sweep(tmp_path / "strict", "--scenario", "approach",
                                     "--scenario", "hand_launch", "--runs", "2")  # fmt: skip
    s = meta["recommendation"][0]
    ev = s["evidence"]
    assert ev["max_risk_per_1000_flights"] == 0.1 and not ev["qualified"]  # the default target
    assert all(r["qualified"] == "0" for r in rows)
    # 2 flights cannot show 1 in 10 000: the flights that would are stated, more than flown
    assert ev["flights_needed_n"] > ev["recommended"]["flights_n"] == 2
    assert ev["additional_flights_n"] == ev["flights_needed_n"] - 2
    assert f"{ev['flights_needed_n']} flights ({ev['additional_flights_n']} more)" in ev["message"]
    assert ev["message"] in out and ev["message"] in params
    assert "NOT met" in params and "target 0.1 per 1000 flights: NOT met" in out
    # the .params file then holds the rule on observed counts' choice, and says whose evidence
    chosen = s["recommended"]["point_index"]
    assert ev["recommended"]["point_index"] == chosen
    row = rows[chosen]
    assert _values(params) == pytest.approx(
        {"LNDFW_AIRSPD_MAX": float(row["LNDFW_AIRSPD_MAX"]),
         "LNDFW_XYACC_MAX": float(row["LNDFW_VELI_MAX"])}
    )  # fmt: skip
    grid = [r for r in rows if r["point"] == "grid"]
    nb = _nearest_bad(grid, chosen, ["LNDFW_AIRSPD_MAX", "LNDFW_VELI_MAX"])
    assert (ev["nearest_bad"] or {}).get("point_index") == nb


def test_a_reachable_target_picks_the_lowest_held_landing_delay(tmp_path: Path) -> None:
    # approach only: no hand segment, so only false disarm in the air is bounded; 5 plain
    # Monte Carlo flights without one bound it at 1 - 0.05 ** (1 / 5) = 451 per 1000 flights
    out, meta, rows, params = _sweep(
        tmp_path / "loose", "--scenario", "approach", "--runs", "5", "--max-risk", "999",
        "--importance", "off",
    )  # fmt: skip
    s = meta["recommendation"][0]
    ev = s["evidence"]
    grid = [r for r in rows if r["point"] == "grid"]
    ok = [
        i
        for i, r in enumerate(grid)
        if _f(r["false_disarm_upper_per_1000_flights"]) < 999
        and not _f(r["disarm_in_hand_upper_per_1000_flights"]) >= 999
    ]
    assert [i for i, r in enumerate(grid) if r["qualified"] == "1"] == ok
    assert ok, "5 flights without a false disarm bound it below 999 per 1000 flights"
    assert ev["qualified"] and ev["n_qualified"] == len(ok)
    delays = [_f(grid[i]["held_landing_p95_s"]) for i in ok]
    best = ok[int(np.argmin([d if not math.isnan(d) else math.inf for d in delays]))]
    chosen = s["recommended"]["point_index"]
    assert chosen == best == ev["recommended"]["point_index"]
    assert s["rule"] == ev["rule"] and "held-landing delay" in s["rule"]
    # the JSON, the summary and the .params comment state the evidence table's numbers
    rec = ev["recommended"]
    row = grid[chosen]
    assert rec["flights_n"] == int(row["flights_n"]) == 5
    # the table has fixed 4 decimals (fwland.io.csvformat.fmt_metric)
    assert rec["flight_hours"] == pytest.approx(_f(row["flight_hours"]), abs=5e-5)
    fd = rec["rates"]["false_disarm"]
    assert fd["upper_per_1000_flights"] == pytest.approx(
        _f(row["false_disarm_upper_per_1000_flights"]), rel=1e-3
    )
    assert f"evidence (zagi/px4): 5 flights, {rec['flight_hours']:.2f} flight hours" in out
    assert "target 999 per 1000 flights: met" in params
    assert f"5 flights, {rec['flight_hours']:.2f} flight hours" in params
    upper = fd["upper_per_1000_flights"]
    assert f"upper 95 % {upper:.0f}" in params or f"upper 95 % {upper:.3g}" in params
    assert _values(params)["LNDFW_AIRSPD_MAX"] == float(row["LNDFW_AIRSPD_MAX"])
