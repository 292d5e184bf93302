"""The detector's filter pass (fwland.detector.fast_landed.filter_pass: float32 runs through
scipy's lfilter, the cycles between them one at a time) equals its cycle-by-cycle form
(filter_pass_loop, which reads like PX4's AlphaFilter) on every input: gates, resets, the
acceleration's update flag, NaN and infinite inputs, values near float32's range, signed
inputs."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fwland.core.profiles import get_profile
from fwland.detector.fast_landed import Prepared, filter_pass, filter_pass_loop

SPECIAL = (np.nan, np.inf, -np.inf, 3.0e38, -3.0e38, 0.0, -0.0, 1e-40)


@st.composite
def cases(draw: st.DrawFn) -> tuple[Prepared, np.ndarray]:
    n = draw(st.integers(1, 400))
    seed = draw(st.integers(0, 2**32 - 1))
    g = np.random.default_rng(seed)
    scale = 10.0 ** draw(st.floats(-3, 38))

    def flags(p: float) -> np.ndarray:
        return g.random(n) < p

    b_u = []
    for _ in range(5):
        b = g.standard_normal(n) * scale
        if draw(st.booleans()):
            b = np.abs(b)
        special = flags(draw(st.sampled_from((0.0, 0.01, 0.2))))
        b[special] = g.choice(SPECIAL, int(special.sum()))
        with np.errstate(over="ignore"):  # beyond float32's range: inf, as the detector casts
            b_u.append(b.astype(np.float32).astype(np.float64))
    zeros = np.zeros(n, dtype=bool)
    prep = Prepared(
        profile=get_profile("px4-1.18"),
        t_us=np.arange(n, dtype=np.int64) * 10_000,
        armed_in=zeros,
        armed_raw=zeros,
        fresh=zeros,
        clamp_in=zeros,
        clamp=zeros,
        xy_reset=flags(draw(st.sampled_from((0.0, 0.05, 0.5)))),
        as_invalid=flags(draw(st.sampled_from((0.0, 0.05, 0.5)))),
        rot_check=zeros,
        acc_update=~flags(draw(st.sampled_from((0.0, 0.05, 0.5)))),
        b_u=tuple(b_u),
    )
    gate = ~flags(draw(st.sampled_from((0.0, 0.02, 0.5, 1.0))))
    return prep, gate


@settings(max_examples=300, deadline=None)
@given(cases())
def test_filter_pass_equals_the_cycle_by_cycle_form(case: tuple[Prepared, np.ndarray]) -> None:
    prep, gate = case
    fast, slow = filter_pass(prep, gate), filter_pass_loop(prep, gate)  # and no warning
    for f, s in zip(fast, slow, strict=True):
        assert f.dtype == s.dtype == np.float32
        # equal values (a zero's sign aside: -0.0 == 0.0 for every comparison the detector makes)
        assert np.array_equal(f, s, equal_nan=True)
