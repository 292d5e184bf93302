"""The counts-or-tail estimator (fwland.metrics.risk) and the recommendation with evidence
(fwland.metrics.evidence)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwland.core.seeding import rng
from fwland.metrics.evidence import (
    DEFAULT_MAX_RISK_PER_1000_FLIGHTS,
    PointEvidence,
    flights_needed,
    nearest_bad,
    point_evidence,
    recommend_with_risk,
)
from fwland.metrics.rates import clopper_pearson_upper, rule_of_three_upper
from fwland.metrics.risk import event_rate


def test_few_runs_without_events_fall_back_to_the_rule_of_three() -> None:
    r = event_rate(np.full(40, 3.0), "false_disarm")
    assert r.method == "counts" and "rule of three" in r.reason
    assert r.upper == pytest.approx(rule_of_three_upper(40))
    assert r.upper_per_1000_flights == pytest.approx(72.2, abs=0.1)


def test_many_events_let_the_count_decide() -> None:
    m = 2.0 + rng(1, "c").standard_normal(1000)  # P(m < 0) = 2.3 %
    r = event_rate(m, "false_landed")
    k = int(np.sum(m < 0))
    assert k >= 5 and r.method == "counts" and f"{k} events" in r.reason
    assert r.upper == pytest.approx(clopper_pearson_upper(k, 1000))
    assert r.tail is None


def test_zero_events_in_many_runs_use_the_tail_and_beat_the_rule_of_three() -> None:
    m = 4.5 + rng(2, "t").standard_normal(2000)  # P = 3.4e-6
    r = event_rate(m, "false_disarm")
    assert r.events_n == 0 and r.method == "tail" and "peaks over threshold" in r.reason
    assert r.tail is not None and r.counts.upper == pytest.approx(rule_of_three_upper(2000))
    assert 3.4e-6 <= r.upper < r.counts.upper


def test_a_tail_that_contradicts_the_count_is_rejected() -> None:
    # a smooth bulk far from 0 plus 3 isolated events: the tail says "never", the count disagrees
    m = np.concatenate([6.0 + 0.2 * rng(3, "x").standard_normal(2000), [-5.0, -5.0, -5.0]])
    r = event_rate(m, "disarm_in_hand")
    assert r.events_n == 3 and r.method == "counts" and "outside the count" in r.reason
    assert r.tail is not None


def test_subset_rates_per_hour_and_nan_runs() -> None:
    m = np.concatenate([np.full(500, 2.0), np.full(100, np.nan)])
    hours = np.full(600, 0.05)  # 3 minutes airborne per flight
    r = event_rate(m, "missed_landing", flight_hours=hours)
    assert r.flights_n == 500 and r.flight_hours == pytest.approx(25.0)
    assert r.upper_per_flight_hour == pytest.approx(r.upper / 0.05)
    with pytest.raises(ValueError, match="all nan"):
        event_rate(np.full(3, np.nan))


def evidence(
    index: int, x: float, fd: float, dh: float, delay: float, n: int = 2000
) -> PointEvidence:
    """A point whose false disarm / disarm in hand margins are normal with these means."""
    g = rng(4, "ev", index)
    margins = {
        ("false_disarm", "LNDFW_AIRSPD_MAX"): fd + g.standard_normal(n),
        ("disarm_in_hand", "LNDFW_AIRSPD_MAX"): dh + g.standard_normal(n),
        ("premature_takeoff", "LNDFW_AIRSPD_MAX"): 5.0 + g.standard_normal(n),
    }
    return point_evidence(
        index, {"LNDFW_AIRSPD_MAX": x}, margins, delay, flight_hours=np.full(n, 0.01)
    )


def test_recommendation_picks_the_fastest_safe_setting() -> None:
    pts = [
        evidence(0, 4.0, fd=8.0, dh=8.0, delay=3.0),  # safe, slow
        evidence(1, 6.0, fd=8.0, dh=8.0, delay=2.0),  # safe, faster: chosen
        evidence(2, 8.0, fd=0.5, dh=8.0, delay=1.0),  # fastest but disarms in the air
    ]
    rec = recommend_with_risk(pts)
    assert rec.qualified and rec.index == 1 and rec.qualified_indices == (0, 1)
    assert rec.max_risk_per_1000_flights == DEFAULT_MAX_RISK_PER_1000_FLIGHTS == 0.1
    ev = rec.evidence
    assert ev is not None and ev.flights_n == 2000 and ev.flight_hours == pytest.approx(20.0)
    assert ev.rates["false_disarm"].method == "tail"
    assert ev.upper_per_1000("false_disarm") < 0.1
    assert ev.closest_margins[("false_disarm", "LNDFW_AIRSPD_MAX")] > 0
    near = rec.nearest_bad
    assert near is not None and near.index == 2 and "false_disarm" in near.events
    assert near.delta == {"LNDFW_AIRSPD_MAX": pytest.approx(2.0)}


def test_no_setting_qualifies_and_the_flights_that_would_decide() -> None:
    pts = [evidence(0, 4.0, fd=8.0, dh=8.0, delay=3.0, n=300)]  # bound too wide with 300 runs
    rec = recommend_with_risk(pts)
    assert not rec.qualified and rec.index is None
    assert "no grid point meets the target" in rec.message
    fd = pts[0].rates["false_disarm"]
    assert fd.rate < 1e-4 < fd.upper  # estimate below the target, bound above it
    assert rec.flights_needed_n is not None and rec.flights_needed_n > 300
    assert rec.additional_flights_n == rec.flights_needed_n - 300
    assert rec.flights_needed_n == flights_needed(fd, 1e-4)  # the binding event decides


def test_no_flights_help_when_the_estimate_is_above_the_target() -> None:
    pts = [evidence(0, 4.0, fd=1.0, dh=8.0, delay=3.0)]  # P(false disarm) = 16 %
    rec = recommend_with_risk(pts)
    assert rec.index is None and rec.flights_needed_n is None
    assert "more flights would not change that" in rec.message


def test_nearest_bad_is_none_when_nothing_was_seen() -> None:
    pts = [evidence(0, 4.0, 8.0, 8.0, 3.0), evidence(1, 5.0, 8.0, 8.0, 2.0)]
    assert nearest_bad(pts, 0) is None
    assert math.isinf(PointEvidence(0, {}, 0, 0.0, {}, 1.0).upper_per_1000("false_disarm"))
