"""``fwland logs``: the bundled logs, copies with topics removed and broken copies at once.

The corpus: the four bundled logs (tests/data/ulog), the fixed-wing log without its acceleration,
without its airspeed and without vehicle_land_detected (tests/ulog_edit.py), and four that cannot
be replayed: a corrupt copy, a truncated one, a text file named .ulg and a quadrotor log whose
vehicle_status says rover. Checked: the per-log table against single replays, the skipped list
and its reasons, byte-identical files for --jobs 1 and 2, and the aggregate against the per-log
grid rows (the runs table, and the single replay's own grid.csv columns).
"""

from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from fwland.logs.dispatch import replay_log
from fwland.logs.mc_replay import McReplayResult
from fwland.study.corpus import CorpusConfig, collect_logs, run_corpus
from fwland.study.corpus_report import summary_lines
from tests.helpers import DATA, corrupt_copy, real_log
from tests.ulog_edit import drop_topics, set_field

FW = real_log()
GRID = {"LNDFW_AIRSPD_MAX": (4.0, 8.0), "LNDFW_VEL_XY_MAX": (3.0, 5.0, 6.0),
        "LNDMC_Z_VEL_MAX": (0.1, 0.25)}  # fmt: skip
REPLAYED = (
    "fw/fw_f16_v1.11.3_takeoff.ulg",
    "fw/no_acceleration.ulg",
    "fw/no_airspeed.ulg",
    "fw/no_land_detected.ulg",
    "mc/mc_quad_sitl_v1.15.0.ulg",
    "mc/mc_quad_v1.15.1_battery_brownout.ulg",
    "mc/mc_quad_v1.16.1.ulg",
)
SKIPPED = {
    "broken/corrupt.ulg": "corrupt",
    "broken/notes.ulg": "not a PX4 ULog",
    "broken/rover.ulg": "rover",
    "broken/truncated.ulg": "truncated",
}


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("corpus") / "logs"
    for sub in ("fw", "mc", "broken"):
        (root / sub).mkdir(parents=True)
    shutil.copy(FW, root / "fw" / FW.name)
    drop_topics(FW, root / "fw" / "no_acceleration.ulg", {"sensor_combined"})
    drop_topics(FW, root / "fw" / "no_airspeed.ulg", {"airspeed_validated", "airspeed"})
    drop_topics(FW, root / "fw" / "no_land_detected.ulg", {"vehicle_land_detected"})
    for log in sorted((DATA / "ulog").glob("mc_*.ulg")):
        shutil.copy(log, root / "mc" / log.name)
    corrupt_copy(FW, root / "broken" / "corrupt.ulg")
    (root / "broken" / "truncated.ulg").write_bytes(FW.read_bytes()[:700_001])
    (root / "broken" / "notes.ulg").write_text("not a log\n")
    quad = DATA / "ulog" / "mc_quad_v1.16.1.ulg"
    set_field(quad, root / "broken" / "rover.ulg", "vehicle_status", {"vehicle_type": 3}, 0,
              2**63)  # fmt: skip
    (root / "fw" / "readme.txt").write_text("ignored: not a .ulg")
    return root


def _run(corpus: Path, out: Path, jobs: int) -> tuple[object, dict[str, bytes]]:
    res = run_corpus(CorpusConfig(inputs=(str(corpus),), output_dir=str(out), grid=GRID, jobs=jobs))
    return res, {p.name: p.read_bytes() for p in sorted(out.iterdir())}


@pytest.fixture(scope="module")
def runs(
    corpus: Path, tmp_path_factory: pytest.TempPathFactory
) -> dict[int, tuple[object, dict[str, bytes]]]:
    base = tmp_path_factory.mktemp("out")
    return {jobs: _run(corpus, base / f"jobs{jobs}", jobs) for jobs in (1, 2)}


def rows(files: dict[str, bytes], name: str) -> list[dict[str, str]]:
    return list(csv.DictReader(files[name].decode().splitlines()))


def num(x: str) -> float:
    return float(x)


def test_logs_are_found_and_named_relative_to_the_input(corpus: Path) -> None:
    base, logs = collect_logs([str(corpus)])
    assert base == corpus.resolve()
    assert [n for n, _ in logs] == sorted([*REPLAYED, *SKIPPED])  # readme.txt is not a log
    # the same log given twice (a file inside a given directory) is replayed once, and names
    # stay relative to the common directory
    base2, logs2 = collect_logs([str(corpus / "fw"), str(corpus / "fw" / FW.name)])
    assert base2 == (corpus / "fw").resolve()
    assert [n for n, _ in logs2] == sorted(n.removeprefix("fw/") for n in REPLAYED[:4])


def test_every_file_is_byte_identical_for_jobs_1_and_2(runs: dict) -> None:
    one, two = runs[1][1], runs[2][1]
    assert sorted(one) == sorted(two)
    expected = {"fixed_wing.csv", "fixed_wing_logs.csv", "fixed_wing_runs.csv",
                "fixed_wing_recommended.params", "multicopter.csv", "multicopter_logs.csv",
                "multicopter_runs.csv", "multicopter_recommended.params", "skipped.csv",
                "logs.json"}  # fmt: skip
    assert expected <= set(one)
    assert any(n.startswith("fixed_wing_") and n.endswith(".png") for n in one)  # two FW axes
    for name in one:
        assert one[name] == two[name], name


def test_no_absolute_path_or_time_in_the_outputs(runs: dict, corpus: Path) -> None:
    files = runs[1][1]
    for name, data in files.items():
        if name.endswith((".csv", ".json", ".params")):
            text = data.decode()
            assert str(corpus) not in text and str(corpus.resolve()) not in text, name
            assert "time_utc" not in text


def test_skipped_logs_are_listed_with_their_reason(runs: dict) -> None:
    res, files = runs[1]
    skipped = {r["log"]: r for r in rows(files, "skipped.csv")}
    assert sorted(skipped) == sorted(SKIPPED)
    for name, phrase in SKIPPED.items():
        assert skipped[name]["status"] == "skipped"
        assert phrase in skipped[name]["reason"], skipped[name]["reason"]
        assert "\n" not in skipped[name]["reason"]
    lines = summary_lines(res.records, res.summaries)  # type: ignore[attr-defined]
    assert sum(1 for ln in lines if ln.startswith("skipped:")) == len(SKIPPED)


def test_the_per_log_table_is_the_single_replays(runs: dict, corpus: Path) -> None:
    """Each row is what `fwland replay LOG` gives for that log (times to the microsecond)."""
    files = runs[1][1]
    table = {r["log"]: r for r in rows(files, "fixed_wing_logs.csv")}
    table |= {r["log"]: r for r in rows(files, "multicopter_logs.csv")}
    assert sorted(table) == sorted(REPLAYED)
    for name in REPLAYED:
        res = replay_log(corpus / name)
        row = table[name]
        assert row["profile"] == res.profile.name and row["agrees"] == "1" == str(int(res.agrees))
        if isinstance(res, McReplayResult):
            pairs = [(m.logged_s, m.replay_s) for m in res.matches
                     if m.stage == "landed" and m.logged_s is not None]  # fmt: skip
            assert row["detector"] == "multicopter"
            assert len(pairs) == 2  # a takeoff and a landing
            got = [(num(row["logged_takeoff_s"]), num(row["replay_takeoff_s"])),
                   (num(row["logged_landing_s"]), num(row["replay_landing_s"]))]  # fmt: skip
        else:
            pairs = [(m.logged_s, m.replay_s) for m in res.matches if m.logged_s is not None]
            assert row["detector"] == "fixed-wing" and row["substitutions_n"] == str(
                len(res.substitutions)
            )
            got = [(num(row["logged_takeoff_s"]), num(row["replay_takeoff_s"]))]
            assert math.isnan(num(row["logged_landing_s"]))
        np.testing.assert_allclose(got, pairs, atol=1e-6)
        fired = np.asarray(res.output.t_s if not isinstance(res, McReplayResult) else res.t_log_s)
        fired = fired[np.asarray(res.output.disarm, bool)]
        replay_disarm = num(row["replay_disarm_s"])
        assert (math.isnan(replay_disarm) and fired.size == 0) or np.isclose(
            replay_disarm, fired[0], atol=1e-6
        )


def test_topic_removed_copies_name_what_stood_in_and_keep_the_takeoff(runs: dict) -> None:
    table = {r["log"]: r for r in rows(runs[1][1], "fixed_wing_logs.csv")}
    full = table["fw/fw_f16_v1.11.3_takeoff.ulg"]
    assert full["substitutions"] == "specific force: sensor_combined.accelerometer_m_s2"
    assert "specific force: vehicle_local_position.ax/ay/az" in table["fw/no_acceleration.ulg"][
        "substitutions"]  # fmt: skip
    assert "airspeed: not logged" in table["fw/no_airspeed.ulg"]["substitutions"]
    ld = table["fw/no_land_detected.ulg"]
    assert ld["reference"] == "commander messages" and "logged landed state" in ld["substitutions"]
    for name in ("fw/no_acceleration.ulg", "fw/no_airspeed.ulg", "fw/no_land_detected.ulg"):
        assert table[name]["replay_takeoff_s"] == full["replay_takeoff_s"], name
    assert num(ld["logged_takeoff_s"]) - num(full["logged_takeoff_s"]) == pytest.approx(
        0.0029, abs=0.0005
    )


def test_the_aggregate_is_the_per_log_grid_rows_aggregated(runs: dict) -> None:
    """Per point: counts and rates recomputed from the runs table, the p95 and median delays
    as order statistics of its rows (a missed detection counting as infinite)."""
    files = runs[1][1]
    for prefix, n_logs in (("fixed_wing", 4), ("multicopter", 3)):
        agg = rows(files, f"{prefix}.csv")
        per = rows(files, f"{prefix}_runs.csv")
        assert len(per) == n_logs * len(agg)
        for a in agg:
            mine = [r for r in per if r["point_index"] == a["point_index"]]
            assert len(mine) == n_logs == int(a["runs_n"])
            assert {r["point"] for r in mine} == {a["point"]}
            for name, src, subset in (("false_landed", "false_landed_count", None),
                                      ("premature_takeoff", "premature_takeoff", "has_launch"),
                                      ("missed_landing", "missed_landing", "has_landing"),
                                      ("false_disarm", "false_disarm", None)):  # fmt: skip
                runs_in = [r for r in mine if subset is None or r[subset] == "1"]
                k = sum(1 for r in runs_in if int(r[src]) > 0)
                assert int(a[f"{name}_n"]) == k, (prefix, a["point_index"], name)
                if runs_in:
                    assert num(a[f"{name}_rate"]) == pytest.approx(k / len(runs_in), abs=1e-4)
            delays = sorted(
                math.inf if r["takeoff_delay_s"] == "nan" else num(r["takeoff_delay_s"])
                for r in mine
                if r["has_launch"] == "1"
            )
            p95 = delays[math.ceil(0.95 * len(delays)) - 1]
            assert a["takeoff_delay_p95_s"] == ("inf" if math.isinf(p95) else f"{p95:.4f}")


def test_the_runs_rows_agree_with_the_single_replays_grid_csv(corpus: Path, runs: dict) -> None:
    """An independent check: `fwland replay LOG --grid` (grid.csv, the replay's own columns)
    on the fixed-wing log gives, per point, the first takeoff the runs table measures: its
    takeoff delay where the takeoff is not premature, and a takeoff more than the tolerance
    before the logged one where it is."""
    per = [r for r in rows(runs[1][1], "fixed_wing_runs.csv")
           if r["log"] == "fw/fw_f16_v1.11.3_takeoff.ulg" and r["point"] == "grid"]  # fmt: skip
    fw_grid = {k: v for k, v in GRID.items() if k.startswith("LNDFW")}
    res = replay_log(corpus / "fw" / FW.name, grid=fw_grid)
    assert len(res.grid_rows) == len(per) == 6
    for g, r in zip(res.grid_rows, per, strict=True):
        assert (g["LNDFW_AIRSPD_MAX"], g["LNDFW_VEL_XY_MAX"]) == (
            num(r["LNDFW_AIRSPD_MAX"]),
            num(r["LNDFW_VEL_XY_MAX"]),
        )
        assert int(g["false_landed_n"]) == int(r["false_landed_count"])
        assert int(g["disarm_in_air"]) <= int(r["false_disarm"])
        if r["premature_takeoff"] == "1":
            assert g["takeoff_diff_s"] < -0.3
        else:
            assert num(r["takeoff_delay_s"]) == pytest.approx(g["takeoff_diff_s"], abs=1e-4)
    assert {r["premature_takeoff"] for r in per} == {"0", "1"}  # both cases are exercised


def test_the_recommendation_follows_the_sweep_rule(runs: dict) -> None:
    res = runs[1][0]
    by = {s["detector"]: s for s in res.summaries}  # type: ignore[attr-defined]
    fw = by["fixed-wing"]
    assert fw["qualified"] and fw["recommended"]["premature_takeoff_n"] == 0
    # the lowest p95 takeoff delay among the points without a premature takeoff: the log's own
    assert fw["recommended"]["values"] == {"LNDFW_AIRSPD_MAX": 8.0, "LNDFW_VEL_XY_MAX": 5.0}
    mc = by["multicopter"]
    assert mc["recommended"]["values"] == {"LNDMC_Z_VEL_MAX": 0.25}  # 0.1 lands 0.6-1.1 s late
    assert mc["recommended"]["landing_delay_p95_s"] < mc["points"]["default"][
        "landing_delay_p95_s"] + 1e-9  # fmt: skip


def test_a_dask_cluster_writes_the_same_files(corpus: Path, runs: dict, tmp_path: Path) -> None:
    """--executor dask (a local cluster of one worker) gives the process pool's bytes."""
    pytest.importorskip("distributed")
    out = tmp_path / "dask"
    run_corpus(CorpusConfig(inputs=(str(corpus),), output_dir=str(out), grid=GRID, jobs=1,
                            executor="dask"))  # fmt: skip
    got = {p.name: p.read_bytes() for p in sorted(out.iterdir())}
    assert got == runs[2][1]
