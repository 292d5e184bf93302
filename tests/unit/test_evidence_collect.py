"""The sweep's evidence pieces: bounded-memory collection gives the rates of the full margin
arrays, per-flight rates combine the segments, and the recommendation rule with its evidence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwland.metrics.definitions import RunMetrics
from fwland.metrics.flight_risk import SegmentRuns, flight_rate, flights_needed
from fwland.metrics.risk import event_rate
from fwland.study.evidence_collect import SegmentEvidence, margin_key, weighted_quantile
from fwland.study.evidence_report import PathEvidence
from fwland.study.recommend import EVIDENCE_RULE, recommend_with_evidence

P = 3
AXIS = "LNDFW_AIRSPD_MAX"


def _metrics(false_disarm: np.ndarray, delay: float = 1.0, flying: int = 0) -> RunMetrics:
    z = np.zeros(P)
    zb = np.zeros(P, bool)
    return RunMetrics(
        landing_delay_s=np.full(P, delay),
        landing_delay_rest_s=z,
        missed_landing=zb,
        disarm_delay_s=z,
        false_landed_count=false_disarm.astype(np.int64),
        false_landed_total_s=z,
        false_landed_longest_s=z,
        false_disarm=false_disarm,
        false_flying_count=np.full(P, flying, np.int64),
        false_flying_s=z,
        takeoff_delay_s=z,
        missed_takeoff=zb,
        premature_takeoff=zb,
        disarm_in_hand=zb,
        has_touchdown=True,
        has_rest=True,
        has_landing=True,
    )


def _segment(margins: np.ndarray, log_w: np.ndarray, keep: int) -> SegmentEvidence:
    seg = SegmentEvidence(P, (AXIS,), keep)
    for i in range(margins.shape[0]):
        m = margins[i]
        rec = {margin_key(e, AXIS): m.tolist() for e in ("false_disarm", "false_landed")}
        seg.add(_metrics(m < 0), float(log_w[i]), 36.0, rec)
    seg.finish()
    return seg


@pytest.mark.parametrize("weighted", [False, True])
def test_kept_margins_give_the_rates_of_the_full_arrays(weighted: bool) -> None:
    g = np.random.default_rng(5)
    n = 1500
    margins = g.normal([3.0, 2.6, 0.8], 1.0, size=(n, P))  # ~0, ~3 and ~300 events
    log_w = np.log(g.uniform(0.2, 5.0, n)) if weighted else np.zeros(n)
    seg = _segment(margins, log_w, keep=70)
    w = np.exp(log_w) if weighted else None
    for point in range(P):
        full = event_rate(margins[:, point], "false_disarm", w, None, 0.99, max_weight=5.0)
        kept = event_rate(
            seg.margins_at("false_disarm", point, AXIS), "false_disarm", w, None, 0.99,
            max_weight=5.0,
        )  # fmt: skip
        assert kept.method == full.method and kept.events_n == full.events_n
        assert kept.upper_per_1000_flights == pytest.approx(full.upper_per_1000_flights, rel=1e-12)
        assert seg.closest("false_disarm", AXIS, point) == pytest.approx(margins[:, point].min())
    methods = {
        event_rate(margins[:, p], "x", w, None, 0.99, max_weight=5.0).method for p in range(P)
    }
    assert methods == {"tail", "counts"}  # both branches compared


def test_sign_of_a_margin_follows_the_detector() -> None:
    seg = SegmentEvidence(P, (AXIS,), 20)
    m = np.array([0.5, -0.5, 2.0])
    events = np.array([True, False, False])  # the detector disagrees at the first two points
    seg.add(_metrics(events), 0.0, 10.0, {margin_key("false_disarm", AXIS): m.tolist()})
    seg.finish()
    got = [seg.margins_at("false_disarm", p, AXIS)[0] for p in range(P)]
    assert got[0] < 0 < got[1] and got[2] == 2.0 and seg.sign_mismatch_n == 2


def test_flight_rate_bonferroni_sum_and_exposure() -> None:
    hours = np.full(1000, 0.01)
    a = SegmentRuns(np.where(np.arange(1000) < 20, -1.0, np.inf), None, hours)
    b = SegmentRuns(np.where(np.arange(1000) < 10, -1.0, np.inf), None, hours)
    r = flight_rate("false_disarm", {"loiter": a, "approach": b, "ground_wind": a})
    assert r is not None and set(r.segments) == {"loiter", "approach"}  # parked: no air time
    assert all(s.confidence == pytest.approx(0.975) for s in r.segments.values())
    assert r.rate == pytest.approx(1 - 0.98 * 0.99)
    assert r.upper == pytest.approx(sum(s.upper for s in r.segments.values()))
    assert r.hours_per_flight == pytest.approx(0.02)
    assert r.upper_per_flight_hour == pytest.approx(r.upper / 0.02)
    assert r.flights_n == 1000 and r.events_n == 30


def test_flights_needed_counts_zero_events() -> None:
    none = SegmentRuns(np.full(100, np.inf), None, np.full(100, 0.01))
    r = flight_rate("disarm_in_hand", {"hand_launch": none})
    assert r is not None and r.events_n == 0
    n = flights_needed(r, 1e-3)
    assert n is not None and abs(n - math.log(0.05) / math.log1p(-1e-3)) <= 2  # rule of three
    some = SegmentRuns(np.where(np.arange(100) < 5, -1.0, np.inf), None, np.full(100, 0.01))
    r5 = flight_rate("disarm_in_hand", {"hand_launch": some})
    assert r5 is not None and flights_needed(r5, 1e-3) is None  # estimate 5 % >= target


def test_weighted_quantile_is_the_order_statistic_with_equal_weights() -> None:
    v = np.array([5.0, 1.0, 3.0, np.inf, 2.0])
    assert weighted_quantile(v, np.ones(5), 0.5) == 3.0
    assert weighted_quantile(v, np.ones(5), 0.95) == np.inf
    assert weighted_quantile(v, np.array([1, 1, 1, 0, 1.0]), 0.95) == 5.0
    assert math.isnan(weighted_quantile(np.zeros(0), np.zeros(0), 0.5))


def _path(
    n: int, margins_shift: tuple[float, float, float], flying: tuple[int, ...]
) -> PathEvidence:
    g = np.random.default_rng(1)
    seg = SegmentEvidence(P, (AXIS,), 80)
    for i in range(n):
        m = g.normal(margins_shift, 0.3)
        rec = {margin_key("false_disarm", AXIS): m.tolist()}
        met = _metrics(m < 0, delay=1.0 + 0.1 * (i % 7), flying=0)
        met = RunMetrics(**{**met.__dict__, "false_flying_count": np.array(flying, np.int64)})
        seg.add(met, 0.0, 36.0, rec)
    return PathEvidence({"approach": seg}, (AXIS,), None, [(1.0,), (2.0,), (3.0,)], ("X",))


def test_rule_picks_the_qualified_point_with_the_lowest_held_landing_delay() -> None:
    # point 0: events (fails); points 1 and 2: far from events; point 1 loses landings
    pe = _path(3000, (0.2, 3.0, 3.0), (0, 1, 0))
    pts = pe.grid(P)
    assert pts[1].held_landing_p95_s == math.inf and math.isfinite(pts[2].held_landing_p95_s)
    rec = recommend_with_evidence(pts, max_risk_per_1000_flights=1.0)
    assert rec.rule == EVIDENCE_RULE and rec.qualified
    assert set(rec.qualified_indices) == {1, 2} and rec.index == 2
    assert rec.nearest_bad is not None and rec.nearest_bad.index == 0
    assert pts[2].rates["false_disarm"].method == "tail"


def test_rule_says_how_many_flights_would_decide() -> None:
    pe = _path(400, (3.0, 3.0, 3.0), (0, 0, 0))
    rec = recommend_with_evidence(pe.grid(P), max_risk_per_1000_flights=0.01)
    assert not rec.qualified and rec.flights_needed_n is not None
    assert rec.additional_flights_n == rec.flights_needed_n - 400 > 0
    assert "more" in rec.message
    assert rec.nearest_bad is None  # no event anywhere: no point "where one was seen"


def test_rule_says_when_more_flights_would_not_help() -> None:
    pe = _path(400, (-1.0, -1.0, -1.0), (0, 0, 0))  # false disarms in most runs everywhere
    rec = recommend_with_evidence(pe.grid(P), max_risk_per_1000_flights=1.0)
    assert not rec.qualified and rec.index is None
    assert rec.flights_needed_n is None and rec.additional_flights_n is None
    assert "more flights would not change that" in rec.message
