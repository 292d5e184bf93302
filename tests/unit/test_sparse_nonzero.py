"""fwland.core.arrays.sparse_nonzero is np.nonzero (indices, order, dtype) on 2-D bool masks of
every density and shape, including sizes that are not a multiple of its 8-byte words and
non-contiguous views."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fwland.core.arrays import sparse_nonzero


@settings(max_examples=200, deadline=None)
@given(
    n=st.integers(0, 300),
    p=st.integers(0, 40),
    density=st.sampled_from((0.0, 1e-3, 0.02, 0.5, 1.0)),
    seed=st.integers(0, 2**32 - 1),
    transposed=st.booleans(),
)
def test_sparse_nonzero_is_nonzero(
    n: int, p: int, density: float, seed: int, transposed: bool
) -> None:
    a = np.random.default_rng(seed).random((n, p)) < density
    if transposed:
        a = a.T  # a non-contiguous view
    rows, cols = sparse_nonzero(a)
    want_rows, want_cols = np.nonzero(a)
    assert rows.dtype == want_rows.dtype and cols.dtype == want_cols.dtype
    assert np.array_equal(rows, want_rows) and np.array_equal(cols, want_cols)


def test_sparse_nonzero_needs_two_dimensions() -> None:
    with pytest.raises(ValueError, match="2-D"):
        sparse_nonzero(np.zeros(5, dtype=bool))
