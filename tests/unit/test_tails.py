"""Peaks over threshold (fwland.metrics.tails): the GPD fit against scipy.stats.genpareto, the
threshold choice, and the tail probability on margins whose tail is known exactly."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from fwland.core.seeding import rng
from fwland.metrics.tails import (
    GpdFit,
    choose_threshold,
    fit_gpd,
    max_exceedances,
    tail_probability,
)


@pytest.mark.parametrize("shape", [-0.2, 0.0, 0.3])
def test_fit_agrees_with_scipy_maximum_likelihood(shape: float) -> None:
    g = rng(1, "gpd", repr(shape))
    y = stats.genpareto.rvs(shape, scale=2.0, size=4000, random_state=g)
    mine = fit_gpd(y)
    c, _loc, scale = stats.genpareto.fit(y, floc=0.0)
    assert mine.shape == pytest.approx(c, abs=0.03)
    assert mine.scale == pytest.approx(scale, rel=0.03)
    assert mine.shape == pytest.approx(shape, abs=0.06)  # and both near the truth


def test_survival_is_scipys() -> None:
    fit = GpdFit(0.25, 1.5, 100.0)
    y = np.array([0.0, 0.5, 3.0, 20.0])
    np.testing.assert_allclose(fit.survival(y), stats.genpareto.sf(y, 0.25, scale=1.5))
    bounded = GpdFit(-0.5, 1.0, 100.0)  # finite end at sigma / |xi| = 2
    assert bounded.survival(np.array([2.5]))[0] == 0.0
    assert GpdFit(0.0, 2.0, 1.0).survival(np.array([2.0]))[0] == pytest.approx(math.exp(-1))


def test_weights_act_like_repeated_runs_in_the_fit() -> None:
    g = rng(2, "w")
    y = stats.genpareto.rvs(0.2, scale=1.0, size=300, random_state=g)
    twice = fit_gpd(np.concatenate([y, y]))
    weighted = fit_gpd(y, np.full(y.size, 2.0))
    assert weighted.shape == pytest.approx(fit_gpd(y).shape, abs=1e-9)  # scale-free
    assert twice.shape == pytest.approx(weighted.shape, abs=0.02)


def test_threshold_uses_about_sqrt_n_exceedances() -> None:
    assert max_exceedances(10_000) == 100
    assert max_exceedances(1000) == 31
    assert max_exceedances(100) == 25
    g = rng(3, "th")
    m = 4.0 + g.standard_normal(2500)
    th = choose_threshold(m)
    assert th is not None
    assert 20 <= th.exceedances_n <= 50
    assert np.sum(m < th.u) == th.exceedances_n
    assert len(th.candidates_k) == len(th.candidates_shape) >= 2
    assert choose_threshold(m[:40]) is None  # too few runs for 20 exceedances


def test_exponential_tail_probability() -> None:
    # margin = c - s * Exp(1): every exceedance is exactly exponential, P(m < 0) = exp(-c/s)
    truth = math.exp(-11.0)  # 1.7e-5: a third of an event expected in 20 000 runs
    est = tail_probability(11.0 - rng(4, "exp").exponential(1.0, 20_000))
    assert est is not None
    # extrapolated from u ~ 6 to 11 scale units with sqrt(N) = 141 exceedances: within 3 x
    assert truth / 3 < est.probability < 3 * truth
    assert truth <= est.upper < 8 * truth
    assert est.upper < 3.0 / 20_000  # sharper than the rule of three (9 x the truth)
    assert est.bound == "profile" and est.replicates.size == 0


def test_sure_events_count_and_nan_runs_do_not() -> None:
    m = 5.0 + rng(5, "s").standard_normal(2000)
    base = tail_probability(m)
    with_nan = tail_probability(np.concatenate([m, np.full(500, np.nan)]))
    assert base is not None and with_nan is not None
    assert with_nan.probability == pytest.approx(base.probability)
    sure = tail_probability(np.concatenate([m, [-np.inf] * 2]))
    assert sure is not None
    assert sure.probability >= 2 / 2002


def test_bootstrap_bound_is_seeded() -> None:
    m = 4.0 + rng(6, "b").standard_normal(1500)
    a = tail_probability(m, bound="bootstrap", rng=rng(7, "boot"), bootstrap_n=200)
    b = tail_probability(m, bound="bootstrap", rng=rng(7, "boot"), bootstrap_n=200)
    assert a is not None and b is not None
    assert a.upper == b.upper and a.replicates.size == 200
    with pytest.raises(ValueError, match="needs rng"):
        tail_probability(m, bound="bootstrap")
    with pytest.raises(ValueError, match="unknown bound"):
        tail_probability(m, bound="bayes")


def test_a_light_tail_is_bounded_by_the_exponential_envelope() -> None:
    # a normal margin fits a negative shape; the bound keeps xi >= 0 and so stays above the truth
    truth = 1e-5
    m = stats.norm.isf(truth) + rng(8, "n").standard_normal(2000)
    free = tail_probability(m, shape_floor=None)
    floored = tail_probability(m)
    assert free is not None and floored is not None
    assert floored.fit.shape >= 0.0
    assert floored.upper >= truth
    assert free.probability < floored.probability
