"""fwland.io.jsonsafe.json_safe's fast path for flat lists of plain values gives what the general
recursion gives (written out here as the reference), for every mix of floats (nan, inf, huge),
ints (beyond float range), bools, strings, None, numpy scalars and nested lists, with either
``finite_only``; and the result is a new list (the caller may keep the input)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fwland.io.jsonsafe import json_safe


def reference(obj: Any, finite_only: bool) -> Any:
    """The general path alone: one call per element, as json_safe was before its fast path."""
    if isinstance(obj, Mapping):
        return {str(k): reference(v, finite_only) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [reference(v, finite_only) for v in obj]
    if isinstance(obj, set | frozenset):
        return sorted(reference(v, finite_only) for v in obj)
    if isinstance(obj, np.ndarray):
        return reference(obj.tolist(), finite_only)
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and finite_only and not math.isfinite(obj):
        return None
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


FLOATS = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    (1e308, -1e308, math.nan, math.inf, -math.inf, 0.0, -0.0)
)
SCALARS = (
    FLOATS
    | st.integers(-(10**400), 10**400)
    | st.booleans()
    | st.none()
    | st.text(max_size=3)
    | FLOATS.map(np.float64)
    | st.integers(-5, 5).map(np.int64)
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: (
        st.lists(inner, max_size=6)
        | st.lists(inner, max_size=6).map(tuple)
        | st.dictionaries(st.text(max_size=2), inner, max_size=3)
    ),
    max_leaves=30,
)


def same(a: Any, b: Any) -> bool:
    """Equal, with nan equal to nan and the types kept (True is not 1, 1.0 is not 1)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return (math.isnan(a) and math.isnan(b)) or a == b
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return bool(a == b)


@settings(max_examples=400, deadline=None)
@given(VALUES, st.booleans())
def test_fast_path_equals_the_general_one(obj: Any, finite_only: bool) -> None:
    assert same(json_safe(obj, finite_only=finite_only), reference(obj, finite_only))


@settings(max_examples=200, deadline=None)
@given(st.lists(FLOATS | st.integers(-3, 3) | st.booleans(), max_size=50), st.booleans())
def test_flat_lists(obj: list[Any], finite_only: bool) -> None:
    out = json_safe(obj, finite_only=finite_only)
    assert same(out, reference(obj, finite_only))
    assert out is not obj


def test_a_run_record_list() -> None:
    values = [0.5] * 247 + [math.nan]
    assert json_safe(values)[-1] is None
    assert math.isnan(json_safe(values, finite_only=False)[-1])
    assert json_safe((1, True, "x")) == [1, True, "x"]
