"""Property tests: the margins (fwland.metrics.margins) against the real detector.

For flight-like runs (tests/property/margin_cases.py) and random settings, wherever a margin
says it is exact and is finite: (1) its sign is the event the detector
(:func:`fwland.detector.fast.run_grid`) and the metrics
(:func:`fwland.metrics.reference.run_metrics_reference`) report at the setting; (2) moving the
parameter toward the boundary by a little more than the margin flips the event; (3) moving it
by a little less does not. A last test keeps this from being vacuous: events happen, most
margins are exact, and moving past the boundary is actually tried for every event.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fwland.core.params import ParamSet, canonical_name, param_specs
from fwland.detector.fast import run_grid
from fwland.metrics.margin_axes import AXES, TRIGGER_AXIS, margin_signals
from fwland.metrics.margins import EVENTS, run_margins
from fwland.metrics.reference import run_metrics_reference
from tests.property.margin_cases import KINDS, Case, make_case, messy_case, random_point

#: Step past a boundary, relative to max(1, |setting|): a few float32 ulps (the detector
#: compares float32 thresholds and integer-microsecond trigger times).
PAST = 2e-6
#: Fraction of the margin kept when stopping short of the boundary.
SHORT = 1e-3


def detector_events(case: Case, points: list[ParamSet]) -> dict[str, np.ndarray]:
    grid = run_grid(case.inputs, points)
    assert grid.reference_points == 0
    m = run_metrics_reference(case.truth, grid, [q["COM_DISARM_LAND"] for q in points])
    return {
        "false_landed": m.false_landed_count > 0,
        "false_disarm": m.false_disarm,
        "premature_takeoff": m.premature_takeoff,
        "disarm_in_hand": m.disarm_in_hand,
        "missed_landing": m.missed_landing,
    }


@dataclass
class Tally:
    margins: int = 0
    exact: int = 0
    events: int = 0
    moves: dict[str, int] = field(default_factory=dict)
    failures: list[str] = field(default_factory=list)


def check(seed: int, kind: str, profile: str, n_points: int, tally: Tally) -> None:
    rate = 100.0 if profile == "px4-1.18" else 50.0
    if kind == "messy":
        case = messy_case(seed)
    else:
        case = make_case(seed, kind, rate_hz=rate, jitter=seed % 2 == 1)
    if case.inputs.n < 10:
        return
    g = np.random.default_rng(seed + 7)
    points = [random_point(g, profile) for _ in range(n_points)]
    rm = run_margins(margin_signals(case.inputs, profile), case.truth, points)
    base = detector_events(case, points)
    specs = param_specs(profile)
    moved: list[ParamSet] = []
    expect: list[tuple[str, int, bool, str]] = []
    for event in EVENTS:
        for axis in AXES:
            em = rm.get(event, axis)
            for j, q in enumerate(points):
                m = em.margin[j]
                if math.isnan(m):
                    continue
                tally.margins += 1
                tally.events += bool(m < 0)
                if not em.exact[j]:
                    continue
                tally.exact += 1
                where = f"seed {seed} {kind} {profile} {event} {axis} point {j} margin {m:.6g}"
                if bool(m < 0) != bool(base[event][j]):
                    tally.failures.append(f"sign: {where}, detector {base[event][j]}")
                if not math.isfinite(m) or em.toward[j] == 0:
                    continue
                if axis == TRIGGER_AXIS and profile != "px4-1.18":
                    continue  # fixed trigger time in px4-1.8: not a parameter
                x0, d = q[axis], abs(m)
                scale = max(1.0, abs(x0))
                for past in (False, True):
                    step = d + PAST * scale if past else d * (1 - SHORT)
                    if not past and d * SHORT < 10 * PAST * scale:
                        continue  # too close to call short of the boundary
                    x = x0 + int(em.toward[j]) * step
                    spec = specs[canonical_name(axis, profile)]
                    if not spec.min <= x <= spec.max:
                        continue
                    moved.append(q.with_values({axis: x}))
                    expect.append((event, j, past, f"{where}, moved to {x:.6g}"))
    if not moved:
        return
    after = detector_events(case, moved)
    for i, (event, j, past, where) in enumerate(expect):
        flipped = bool(after[event][i]) != bool(base[event][j])
        tally.moves[event] = tally.moves.get(event, 0) + 1
        if flipped != past:
            what = "did not flip past" if past else "flipped short of"
            tally.failures.append(f"{what} the boundary: {where}")


@pytest.mark.parametrize("profile", ["px4-1.18", "px4-1.8"])
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), kind=st.sampled_from(KINDS))
def test_margin_sign_and_boundary_match_the_detector(profile: str, seed: int, kind: str) -> None:
    tally = Tally()
    check(seed, kind, profile, 4, tally)
    assert tally.failures == []


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_exact_margins_hold_on_messy_traces(seed: int) -> None:
    """NaN/inf, stale local position, clamps and re-arms: feedback everywhere; what the
    margins call exact still matches the detector."""
    tally = Tally()
    check(seed, "messy", "px4-1.18", 4, tally)
    assert tally.failures == []


def test_margin_checks_are_not_vacuous() -> None:
    """Over fixed seeds: every event happens at some settings and not at others, at least 85 %
    of the margins are exact, and moving past / short of the boundary is tried for each."""
    tally = Tally()
    for seed in range(24):
        check(seed, KINDS[seed % 3], "px4-1.18", 5, tally)
    assert tally.failures == []
    assert 0.1 * tally.margins < tally.events < 0.5 * tally.margins
    assert tally.exact >= 0.85 * tally.margins, (tally.exact, tally.margins)
    for event in EVENTS:
        assert tally.moves.get(event, 0) >= 20, (event, tally.moves)
