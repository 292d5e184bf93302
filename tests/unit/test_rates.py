"""Rates and bounds from counts (fwland.metrics.rates), against numbers checked by hand or by
an independent route (the binomial distribution function solved with brentq)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize, stats

from fwland.metrics.rates import (
    clopper_pearson_interval,
    clopper_pearson_lower,
    clopper_pearson_upper,
    count_rate,
    effective_counts,
    effective_sample_size,
    flights_for_zero_event_bound,
    flights_to_decide,
    per_flight_hour,
    rule_of_three_upper,
    weighted_rate,
    wilson_upper,
)


def binomial_upper(k: int, n: int, conf: float = 0.95) -> float:
    """The p with P(X <= k | n, p) = 1 - conf, solved directly (not via the Beta)."""
    return float(optimize.brentq(lambda p: stats.binom.cdf(k, n, p) - (1 - conf), 1e-12, 1 - 1e-12))


@pytest.mark.parametrize(("k", "n"), [(1, 20), (3, 100), (7, 1000), (0, 50)])
def test_clopper_pearson_solves_the_binomial_tail(k: int, n: int) -> None:
    assert clopper_pearson_upper(k, n) == pytest.approx(binomial_upper(k, n), rel=1e-8)


def test_clopper_pearson_known_values() -> None:
    # 1 event in 20 runs: the one-sided 95 % bound is 0.2161 (textbook value)
    assert clopper_pearson_upper(1, 20) == pytest.approx(0.21611, abs=1e-5)
    # 5 of 10: the two-sided 95 % interval is [0.1871, 0.8129]
    lo, hi = clopper_pearson_interval(5, 10)
    assert (lo, hi) == (pytest.approx(0.18709, abs=1e-5), pytest.approx(0.81291, abs=1e-5))
    assert clopper_pearson_upper(10, 10) == 1.0
    assert clopper_pearson_lower(0, 10) == 0.0


@pytest.mark.parametrize("n", [1, 10, 40, 1000, 10_000])
def test_rule_of_three_is_one_minus_alpha_to_the_one_over_n(n: int) -> None:
    assert rule_of_three_upper(n) == pytest.approx(1 - 0.05 ** (1 / n), rel=1e-12)
    assert rule_of_three_upper(n) == pytest.approx(clopper_pearson_upper(0, n), rel=1e-10)
    if n >= 1000:
        assert rule_of_three_upper(n) == pytest.approx(3 / n, rel=0.01)  # "about 3/N"
    # 40 flights without an event: one-sided 95 % bound 7.2 %; the "about 9 %" of issue 14 is
    # the upper end of the two-sided 95 % interval
    assert rule_of_three_upper(40) == pytest.approx(0.0722, abs=1e-4)
    assert clopper_pearson_interval(0, 40)[1] == pytest.approx(0.0881, abs=1e-4)


def test_wilson_one_sided() -> None:
    z = stats.norm.ppf(0.95)
    # k = 0: upper = z^2 / (n + z^2)
    assert wilson_upper(0, 100) == pytest.approx(z * z / (100 + z * z), rel=1e-12)
    assert wilson_upper(5, 100) < clopper_pearson_upper(5, 100)  # tighter than exact


def test_effective_sample_size() -> None:
    assert effective_sample_size([1, 1, 1, 1]) == 4.0
    assert effective_sample_size([1, 0, 0, 0]) == 1.0
    assert effective_sample_size([2, 1, 1]) == pytest.approx(16 / 6)
    assert effective_sample_size([]) == 0.0
    with pytest.raises(ValueError, match="non-negative"):
        effective_sample_size([1, -1])


def test_count_rate_methods() -> None:
    ev = np.zeros(1000, bool)
    r0 = count_rate(ev)
    assert (r0.method, r0.rate, r0.upper) == ("rule_of_three", 0.0, rule_of_three_upper(1000))
    ev[:3] = True
    r = count_rate(ev)
    assert r.events_n == 3 and r.upper == clopper_pearson_upper(3, 1000)
    assert r.rate_per_1000_flights == pytest.approx(3.0)
    assert count_rate(ev, method="wilson").upper == wilson_upper(3, 1000)
    with pytest.raises(ValueError, match="unknown method"):
        count_rate(ev, method="bayes")


def test_weighted_rate_reduces_to_clopper_pearson_with_equal_weights() -> None:
    ev = np.zeros(500, bool)
    ev[:4] = True
    w = np.full(500, 0.7)
    kish = weighted_rate(ev, w, method="kish")
    assert kish.upper == pytest.approx(clopper_pearson_upper(4, 500), rel=1e-9)
    # "estimate": one more event at the largest event weight, i.e. CP on (k + 1, n + 1)
    est = weighted_rate(ev, w)
    assert est.upper == pytest.approx(clopper_pearson_upper(5, 501), rel=1e-9)
    assert est.rate == pytest.approx(4 / 500)


def test_effective_counts_of_an_importance_sample() -> None:
    # one event with a small weight among heavy uneventful runs: Kish counts the heavy runs,
    # the estimate's own spread counts about one event
    w = np.concatenate([[1e-4], np.ones(999)])
    ev = np.zeros(1000, bool)
    ev[0] = True
    k_eff, n_eff = effective_counts(ev, w)
    assert k_eff == pytest.approx(1.0, rel=1e-3)
    rate = 1e-4 / (1e-4 + 999)
    assert n_eff == pytest.approx(1 / rate, rel=1e-3)
    assert weighted_rate(ev, w).upper < 0.1 * weighted_rate(ev, w, method="kish").upper


def test_zero_weighted_events_use_the_largest_possible_weight() -> None:
    ev = np.zeros(1000, bool)
    w = np.full(1000, 0.5)
    r = weighted_rate(ev, w, max_weight=5.0)
    assert r.upper == pytest.approx(5.0 * rule_of_three_upper(1000))
    assert r.method == "weighted_zero_max_w"


def test_flights_needed_to_decide() -> None:
    # zero events: the rule of three below 1e-3 needs 2995 runs
    assert flights_for_zero_event_bound(1e-3) == 2995
    assert rule_of_three_upper(2995) < 1e-3 < rule_of_three_upper(2994)
    n = flights_to_decide(5e-4, 1e-3)
    assert n is not None
    assert clopper_pearson_upper(5e-4 * n, n) < 1e-3 <= clopper_pearson_upper(5e-4 * (n - 1), n - 1)
    bad = flights_to_decide(2e-3, 1e-3)  # above the target: runs that show it fails
    assert bad is not None and clopper_pearson_lower(2e-3 * bad, bad) > 1e-3
    assert flights_to_decide(1e-3, 1e-3) is None


def test_per_flight_hour() -> None:
    assert per_flight_hour(1e-3, 0.5) == pytest.approx(2e-3)
    assert math.isnan(per_flight_hour(1e-3, 0.0))
