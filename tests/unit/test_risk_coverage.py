"""The coverage check (fwland.metrics.coverage, issue 14 item 3): on synthetic margins with a
known rate, the 95 % upper bound of fwland.metrics.risk.event_rate covers the truth in about
95 % of seeded repetitions, and is not absurdly conservative.

200 repetitions per case (scripts/check_risk_coverage.py runs 1000): a binomial standard error
of 1.5 points at 95 %, so observed coverage >= 0.88 fails only a bound that really undercovers.
Where the rate is below 1/N (the count is mostly zero) the bound must be clearly sharper than
the rule of three; where counts decide it must stay within a few times the truth.
"""

from __future__ import annotations

import pytest

from fwland.metrics.coverage import CASES, SyntheticCase, check_coverage
from fwland.metrics.rates import rule_of_three_upper

REPETITIONS = 200


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_upper_bound_covers_the_truth(case: SyntheticCase) -> None:
    r = check_coverage(case, REPETITIONS, seed=20_260_101)
    assert r.repetitions == REPETITIONS and r.nominal == 0.95
    assert r.observed >= 0.88, f"{case.name}: coverage {r.observed:.3f}"
    rule_of_three_ratio = rule_of_three_upper(case.runs_n) / case.truth
    if case.truth * case.runs_n < 0.5:  # the count is mostly zero: the tail must do better
        assert r.zero_count_share > 0.5 or case.importance
        assert r.median_bound_over_truth < 0.6 * rule_of_three_ratio, r
    else:
        assert r.median_bound_over_truth < 6.0, r
    if case.importance:  # the proposal makes the events common: a tight weighted bound
        assert r.zero_count_share < 0.1 and r.median_bound_over_truth < 3.0, r
