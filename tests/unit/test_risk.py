"""The counts-or-tail estimator (fwland.metrics.risk); the recommendation built on it is tested
in tests/unit/test_evidence_collect.py."""

from __future__ import annotations

import numpy as np
import pytest

from fwland.core.seeding import rng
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
