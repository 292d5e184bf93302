"""A log as a run of the sweep's metrics (fwland.study.corpus_metrics): what PX4 logged is the
truth, with the replay's tolerance around each logged transition. Synthetic logs at 10 Hz: on the
ground until 10 s, flying 10-50 s, landed from 50 s; COM_DISARM_LAND 2 s."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwland.logs.topics import LogReference, Transition
from fwland.study.corpus_metrics import log_run_metrics, log_truth

T_GRID_S = np.round(np.arange(0.0, 70.0, 0.1), 6)
TOL = 0.3


def reference(
    *changes: tuple[float, bool], initial: bool = True
) -> tuple[LogReference, np.ndarray]:
    trs = tuple(Transition(t, landed, "log") for t, landed in changes)
    logged = np.full(T_GRID_S.shape, float(initial))
    for tr in trs:
        logged[tr.t_s <= T_GRID_S] = float(tr.landed)
    t = np.array([0.0, *(tr.t_s for tr in trs)])
    vals = np.array([float(initial), *(float(tr.landed) for tr in trs)])
    return LogReference("log", initial, trs, t, vals), logged


REF, LOGGED = reference((10.0, False), (50.0, True))


def landed_column(*changes: tuple[float, bool]) -> np.ndarray:
    """A replay's landed state (boots landed) with the given changes."""
    col = np.ones(T_GRID_S.shape, bool)
    for t, landed in changes:
        col[t <= T_GRID_S] = landed
    return col


def metrics(*columns: np.ndarray, disarms: list[list[float]] | None = None) -> object:
    lt = log_truth(T_GRID_S, LOGGED, REF, TOL)
    landed = np.stack(columns, axis=1)
    disarm = np.zeros(landed.shape, bool)
    for p, times in enumerate(disarms or [[] for _ in columns]):
        for t in times:
            disarm[np.searchsorted(T_GRID_S, t), p] = True
    return log_run_metrics(lt, landed, disarm, np.full(landed.shape[1], 2.0))


def test_the_truth_follows_the_logged_state_with_the_tolerance() -> None:
    lt = log_truth(T_GRID_S, LOGGED, REF, TOL)
    tr = lt.truth
    at = lambda t: int(np.searchsorted(T_GRID_S, t))  # noqa: E731
    assert (lt.t_takeoff_s, lt.t_landing_s) == (10.0, 50.0)
    assert tr.held[at(5.0)] and tr.held[at(9.9)] and not tr.held[at(10.0)]
    assert tr.airborne[at(10.0)] and tr.airborne[at(49.6)] and not tr.airborne[at(49.8)]
    assert tr.on_ground[at(49.8)] and tr.on_ground[at(60.0)] and not tr.on_ground[at(5.0)]
    assert (tr.t_release_s, tr.t_throw_s) == (10.0, pytest.approx(9.7))
    assert tr.t_touchdown_s == pytest.approx(49.7)
    flags = tr.flags()
    assert flags["has_launch"] and flags["has_landing"] and flags["has_touchdown"]


def test_delays_are_signed_against_the_logged_transitions() -> None:
    m = metrics(
        landed_column((10.2, False), (51.0, True)),  # late takeoff, late landing
        landed_column((9.8, False), (49.8, True)),  # both a little early: the same transitions
        landed_column((10.0, False)),  # never lands
    )
    np.testing.assert_allclose(m.takeoff_delay_s, [0.2, -0.2, 0.0], atol=1e-9)
    np.testing.assert_allclose(m.landing_delay_s[:2], [1.0, -0.2], atol=1e-9)
    assert math.isnan(m.landing_delay_s[2])
    assert m.missed_landing.tolist() == [False, False, True]
    assert m.false_landed_count.tolist() == [0, 0, 0]  # an early landing within 0.3 s is none
    assert not m.premature_takeoff.any()


def test_false_landings_premature_takeoffs_and_disarms_are_counted_where_they_happen() -> None:
    m = metrics(
        landed_column((10.0, False), (30.0, True), (33.0, False), (50.0, True)),  # 3 s in flight
        landed_column((5.0, False), (6.0, True), (10.0, False), (50.0, True)),  # before takeoff
        landed_column((10.0, False), (49.0, True)),  # lands 1 s early: a false landing
        disarms=[[32.0], [8.0], []],
    )
    assert m.false_landed_count.tolist() == [1, 0, 1]
    np.testing.assert_allclose(m.false_landed_longest_s, [3.0, 0.0, 0.7], atol=1e-9)
    assert m.false_disarm.tolist() == [True, False, False]  # in the air (and 3 s >= 2 s)
    assert m.premature_takeoff.tolist() == [False, True, False]
    assert m.disarm_in_hand.tolist() == [False, True, False]  # auto-disarm before the takeoff


def test_a_log_that_starts_flying_has_no_launch_and_counts_the_boot_landing() -> None:
    ref, logged = reference((50.0, True), initial=False)
    lt = log_truth(T_GRID_S, logged, ref, TOL)
    assert math.isnan(lt.t_takeoff_s) and lt.t_landing_s == 50.0 and not lt.truth.held.any()
    m = log_run_metrics(
        lt,
        np.stack([landed_column((1.0, False), (50.1, True)), landed_column((5.0, False))], 1),
        np.zeros((T_GRID_S.size, 2), bool),
        [2.0, 2.0],
    )
    assert not lt.truth.flags()["has_launch"]
    # the boot "landed" that outlives the 2 s grace in the air is a false landing (as in a sweep)
    assert m.false_landed_count.tolist() == [0, 1]
    assert m.missed_landing.tolist() == [False, True]
