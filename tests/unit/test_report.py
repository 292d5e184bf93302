"""Report formatting: one fixed format per column kind, byte-stable."""

from __future__ import annotations

import io
import math

import numpy as np

from fwland.io.csvformat import fmt_int, fmt_metric, fmt_value
from fwland.metrics.definitions import POINT_METRICS
from fwland.study.aggregate import aggregate_columns
from fwland.study.report_tables import (
    AGG_KEY_COLUMNS,
    CsvTable,
    aggregate_header,
    runs_header,
    summary_lines,
)


def test_metric_format_is_fixed_and_spells_nan_and_inf() -> None:
    assert fmt_metric(1.23456) == "1.2346"
    assert fmt_metric(np.float64(2)) == "2.0000"
    assert fmt_metric(-0.0) == "0.0000" and fmt_metric(-1e-9) == "0.0000"
    assert fmt_metric(math.nan) == "nan"
    assert (fmt_metric(math.inf), fmt_metric(-math.inf)) == ("inf", "-inf")


def test_value_and_count_formats() -> None:
    assert fmt_value(True) == "1" and fmt_value(np.bool_(False)) == "0"
    assert fmt_value("wet_grass") == "wet_grass" and fmt_value(None) == ""
    assert fmt_value(6.0) == "6" and fmt_value(0.1234567) == "0.123457"
    assert fmt_value(math.nan) == "nan"
    assert fmt_int(3.0) == "3" and fmt_int(math.nan) == "nan"


def test_headers_keep_the_users_grid_names_in_order() -> None:
    agg = aggregate_header(("LNDFW_VELI_MAX", "LNDFW_AIRSPD_MAX"))
    assert agg[: len(AGG_KEY_COLUMNS) + 2] == (
        *AGG_KEY_COLUMNS,
        "LNDFW_VELI_MAX",
        "LNDFW_AIRSPD_MAX",
    )
    assert agg[len(AGG_KEY_COLUMNS) + 2 :] == aggregate_columns()
    runs = runs_header(("LNDFW_VELI_MAX",), ("wind_u10_m_s",))
    assert runs[-1] == "draw_wind_u10_m_s"
    assert all(m in runs for m in POINT_METRICS)


def test_csv_rows_end_in_newline_only() -> None:
    buf = io.StringIO(newline="")
    t = CsvTable(buf, ("a", "b"))
    t.row({"a": "1", "b": "x,y"})
    assert buf.getvalue() == 'a,b\n1,"x,y"\n'


def test_summary_table_has_recommended_and_default_rows() -> None:
    point = {
        "values": {"LNDFW_AIRSPD_MAX": 8.0, "LNDFW_VELI_MAX": 8.0},
        "landing_delay_p95_s": math.inf,
        "missed_landing_rate": 0.25,
        "false_landed_rate": 0.0,
        "false_disarm_rate": 0.0,
        "premature_takeoff_rate": math.nan,
    }
    lines = summary_lines(
        [
            {
                "airframe": "zagi",
                "airspeed_path": "kalman",
                "recommended": point,
                "px4_default": point,
            }
        ]
    )
    assert len(lines) == 4
    assert "recommended" in lines[2] and "PX4 default" in lines[3]
    assert "inf" in lines[2] and "25.0%" in lines[2] and lines[2].rstrip().endswith("-")
