"""Cross-entropy importance sampling (fwland.metrics.importance): the families, the weights of
the defensive mixture, seeded draws and the cross-entropy rounds."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import stats

from fwland.core.seeding import rng
from fwland.metrics.importance import (
    Bernoulli,
    Categorical,
    Driver,
    ImportanceDesign,
    Normal,
    ScaledBeta,
    cross_entropy_update,
    draw,
    effective_share,
    log_weights,
    run_cross_entropy,
    weights,
)


def test_families_logpdf() -> None:
    x = np.array([0.5, 2.0, 9.0])
    np.testing.assert_allclose(ScaledBeta(0.0, 10.0).logpdf(x), -math.log(10.0))
    np.testing.assert_allclose(
        ScaledBeta(0.0, 10.0, 2.0, 5.0).logpdf(x), stats.beta.logpdf(x / 10, 2, 5) - math.log(10)
    )
    assert ScaledBeta(0.0, 10.0).logpdf(np.array([11.0]))[0] == -np.inf
    np.testing.assert_allclose(Normal(1.0, 2.0).logpdf(x), stats.norm.logpdf(x, 1.0, 2.0))
    np.testing.assert_allclose(Bernoulli(0.2).logpdf([True, False]), np.log([0.2, 0.8]))
    c = Categorical(("standing", "run_up"), (0.25, 0.75))
    np.testing.assert_allclose(c.logpdf(["run_up", "standing"]), np.log([0.75, 0.25]))
    assert Categorical.uniform(["a", "b", "c", "d"]).probs == (0.25,) * 4
    with pytest.raises(ValueError, match="sum to 1"):
        Categorical(("a", "b"), (0.5, 0.6))


def gust_design(mean: float = 2.0) -> ImportanceDesign:
    return ImportanceDesign(
        (
            Driver("gust", Normal(0.0, 1.0), Normal(mean, 1.0)),
            Driver("wind_m_s", ScaledBeta(0.0, 10.0), ScaledBeta(0.0, 10.0, 4.0, 2.0)),
            Driver("fault", Bernoulli(0.01), Bernoulli(0.3)),
            Driver("mode", Categorical.uniform(["a", "b"]), Categorical(("a", "b"), (0.9, 0.1))),
        ),
        defensive=0.25,
    )


def test_weights_average_one_and_never_exceed_one_over_defensive() -> None:
    d = gust_design()
    v = draw(d, rng(1, "w"), 200_000)
    w = weights(d, v)
    assert np.mean(w) == pytest.approx(1.0, abs=0.01)  # E_q[p/q] = 1
    assert w.max() <= d.max_weight + 1e-12 and d.max_weight == 4.0
    # an expectation under the nominal, estimated from proposal draws
    g = v["gust"].astype(float)
    assert np.mean(w * (g > 1.5)) == pytest.approx(stats.norm.sf(1.5), rel=0.03)


def test_nominal_design_has_unit_weights_and_draws_are_seeded() -> None:
    nominal = ImportanceDesign(
        (Driver.at_nominal("gust", Normal(0.0, 1.0)), Driver.at_nominal("f", Bernoulli(0.1)))
    )
    v = draw(nominal, rng(2, "n"), 1000)
    np.testing.assert_allclose(log_weights(nominal, v), 0.0, atol=1e-12)
    a, b = draw(gust_design(), rng(3, "s"), 5), draw(gust_design(), rng(3, "s"), 5)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])
    one = draw(gust_design(), rng(3, "s"), 1)  # what a sweep draws for one scenario
    assert {k: x.shape for k, x in one.items()} == dict.fromkeys(a, (1,))
    with pytest.raises(ValueError, match="lack driver"):
        log_weights(gust_design(), {"gust": np.zeros(1)})


def test_design_validation() -> None:
    d = Driver.at_nominal("x", Normal(0.0, 1.0))
    with pytest.raises(ValueError, match="defensive"):
        ImportanceDesign((d,), defensive=0.0)
    with pytest.raises(ValueError, match="unique"):
        ImportanceDesign((d, d))


def test_cross_entropy_moves_the_proposal_to_the_events() -> None:
    """margin = 4.5 - x + 0.3 e with x ~ N(0, 1): events (P = 1.4e-5) need x near 4.5."""
    truth = float(stats.norm.sf(4.5 / math.sqrt(1.09)))
    design = ImportanceDesign((Driver.at_nominal("x", Normal(0.0, 1.0)),), defensive=0.2)
    g = rng(4, "ce")

    def margins_of(v: dict[str, np.ndarray]) -> np.ndarray:
        return 4.5 - v["x"] + 0.3 * g.standard_normal(v["x"].size)

    final, steps = run_cross_entropy(design, margins_of, g)
    levels = [s.level for s in steps]
    assert levels[0] > 2.0 and levels[-1] == 0.0  # from the bulk down to the events
    assert all(b <= a + 0.3 for a, b in itertools.pairwise(levels))
    prop = final.drivers[0].proposal
    assert isinstance(prop, Normal) and 3.5 < prop.mean < 4.8
    v = draw(final, g, 2000)
    m, w = margins_of(v), weights(final, v)
    assert np.mean(m < 0) > 0.1  # events are common under the proposal...
    assert np.sum(w * (m < 0)) / w.sum() == pytest.approx(truth, rel=0.3)  # ...weighted back
    assert 0.0 < effective_share(np.log(w)) < 1.0


def test_cross_entropy_update_validation_and_small_elites() -> None:
    design = ImportanceDesign((Driver.at_nominal("x", Normal(0.0, 1.0)),))
    v = draw(design, rng(5, "v"), 50)
    with pytest.raises(ValueError, match="at least 10 runs"):
        cross_entropy_update(design, v, np.full(50, np.nan))
    step = cross_entropy_update(design, v, np.arange(50.0))  # level = 10 % quantile > 0
    assert step.elite_n >= 5 and step.level > 0


def test_a_mixture_of_rounds_draws_and_weighs_every_component() -> None:
    base = ImportanceDesign((Driver("x", Normal(0.0, 1.0), Normal(4.0, 0.5)),), defensive=0.2)
    mixed = ImportanceDesign(base.drivers, 0.2, earlier=((Normal(2.0, 0.7),),))
    assert len(mixed.components) == 2
    v = draw(mixed, rng(6, "mix"), 100_000)
    x = v["x"].astype(float)
    # 20 % nominal, 40 % each proposal: the middle component fills the gap between them
    assert np.mean((x > 1.5) & (x < 2.5)) == pytest.approx(
        0.2 * (stats.norm.cdf(2.5) - stats.norm.cdf(1.5))
        + 0.4 * (stats.norm.cdf(2.5, 2, 0.7) - stats.norm.cdf(1.5, 2, 0.7))
        + 0.4 * (stats.norm.cdf(2.5, 4, 0.5) - stats.norm.cdf(1.5, 4, 0.5)),
        abs=0.005,
    )
    w = weights(mixed, v)
    assert np.mean(w) == pytest.approx(1.0, abs=0.01)
    assert w.max() <= mixed.max_weight
    with pytest.raises(ValueError, match="one distribution per driver"):
        ImportanceDesign(base.drivers, 0.2, earlier=((Normal(0, 1), Normal(0, 1)),))
