"""The fast (sparse) metrics equal the dense reference on generated traces (DESIGN rule 6)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fwland.metrics.definitions import POINT_METRICS
from fwland.metrics.fast import run_metrics
from fwland.metrics.reference import run_metrics_reference
from fwland.metrics.truth import Truth

N = 400
T = np.round(np.arange(N) * 0.05, 6)  # 20 s at 20 Hz


@dataclass(frozen=True)
class Grid:
    t_s: np.ndarray
    landed: np.ndarray
    disarm: np.ndarray


def _blocks(rng: np.random.Generator, p: int, switch_prob: float) -> np.ndarray:
    flips = rng.random((N, p)) < switch_prob
    start = rng.random(p) < 0.5
    return (np.cumsum(flips, axis=0) + start) % 2 == 1


def _truth(kind: str, rng: np.random.Generator) -> Truth:
    if kind == "approach":
        td = float(rng.uniform(2, 15))
        ground = td - 1e-9 <= T
        rest = td + float(rng.uniform(0, 3))
        return Truth(T, ground, np.zeros(N, bool), ~ground, td, rest)
    if kind == "hand":
        rel = float(rng.uniform(2, 10))
        held = rel - 1e-9 > T
        fail = bool(rng.random() < 0.2)
        return Truth(
            T,
            np.zeros(N, bool),
            held,
            ~held,
            t_throw_s=rel - 0.2,
            t_release_s=rel,
            failed_launch=fail,
        )
    if kind == "parked":
        ground = np.ones(N, bool)
        return Truth(T, ground, np.zeros(N, bool), ~ground, t_rest_s=0.5)
    air = np.ones(N, bool)
    return Truth(T, ~air, ~air, air)


@given(
    seed=st.integers(0, 2**31 - 1),
    kind=st.sampled_from(["approach", "hand", "parked", "air"]),
    switch_prob=st.sampled_from([0.002, 0.02, 0.2]),
    p=st.integers(1, 12),
)
def test_fast_metrics_equal_reference(seed: int, kind: str, switch_prob: float, p: int) -> None:
    rng = np.random.default_rng(seed)
    landed = _blocks(rng, p, switch_prob)
    disarm = rng.random((N, p)) < 0.003
    truth = _truth(kind, rng)
    window = rng.choice([-1.0, 0.5, 2.0], size=p)
    g = Grid(T, landed, disarm)
    fast, ref = run_metrics(truth, g, window), run_metrics_reference(truth, g, window)
    for name in POINT_METRICS:
        a, b = getattr(fast, name), getattr(ref, name)
        assert a.dtype.kind == b.dtype.kind, name
        np.testing.assert_allclose(a.astype(float), b.astype(float), atol=1e-9, err_msg=name)
    for f in fields(fast):
        if f.name not in POINT_METRICS:
            assert getattr(fast, f.name) == getattr(ref, f.name)


def test_fast_metrics_all_landed_and_never_landed() -> None:
    truth = _truth("approach", np.random.default_rng(1))
    for value in (True, False):
        g = Grid(T, np.full((N, 3), value), np.zeros((N, 3), bool))
        fast, ref = run_metrics(truth, g), run_metrics_reference(truth, g)
        for name in POINT_METRICS:
            np.testing.assert_allclose(
                getattr(fast, name).astype(float), getattr(ref, name).astype(float), atol=1e-9
            )
    assert math.isnan(
        run_metrics(truth, Grid(T, np.zeros((N, 1), bool), g.disarm[:, :1])).landing_delay_s[0]
    )
    with pytest.raises(ValueError, match="must be"):
        run_metrics(truth, Grid(T, np.zeros((3, 1), bool), np.zeros((3, 1), bool)))
