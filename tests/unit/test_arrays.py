"""The one zero-order hold (fwland.core.arrays) that every stage samples signals with."""

from __future__ import annotations

import numpy as np

from fwland.core.arrays import hold, hold_index


def test_hold_takes_the_last_sample_at_or_before() -> None:
    src = np.array([0.0, 0.1, 0.2])
    t = np.array([-0.05, 0.0, 0.05, 0.1, 0.25])
    assert hold_index(src, t).tolist() == [-1, 0, 0, 1, 2]
    v = hold(src, np.array([1.0, 2.0, 3.0]), t, -1.0)
    assert list(v) == [-1.0, 1.0, 1.0, 2.0, 3.0]
    assert hold(src, np.zeros(0), t, -1.0).tolist() == [-1.0] * 5  # no samples at all


def test_a_sample_within_the_tolerance_after_a_time_counts_as_at_it() -> None:
    """Simulated clocks are sums of steps: 0.1 + 0.2 lands just after 0.3."""
    src = np.array([0.0, 0.1 + 0.2])
    assert hold_index(src, np.array([0.3])).tolist() == [0]  # exact: the sample is later
    assert hold_index(src, np.array([0.3]), tolerance_s=1e-9).tolist() == [1]
    flags = hold(src, np.array([False, True]), np.array([0.3]), False, tolerance_s=1e-9)
    assert flags.dtype == np.bool_ and flags.tolist() == [True]
