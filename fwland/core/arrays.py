"""Array helpers shared by every table: read-only, shape-checked structs (DESIGN rule 4), and the
one zero-order hold (:func:`hold_index`, :func:`hold`) that samples a signal at other times."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import numpy.typing as npt

#: Simulated clocks (cycles, samples, publications) are sums of steps: a sample this close after a
#: time counts as at it in the sensing stage's holds (PX4 log times are exact and use 0).
CLOCK_TOLERANCE_S = 1e-9

#: The largest |time| (s) a detector input may have: 2**33 s, about 272 years. Below it a float64
#: time resolves every microsecond, so ``round(t_s * 1e6)`` is PX4's integer microsecond clock
#: exactly, and adding any delay fwland accepts (at most a day) stays far inside int64. Unix
#: epoch times (about 1.7e9 s) fit; beyond it the int64 clock would overflow or lose cycles.
MAX_CLOCK_S = 2.0**33

#: Array types of every table (time on axis 0).
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]


def freeze_fields(obj: Any, length_field: str, *, dtypes: dict[str, Any]) -> None:
    """Convert each array field of the frozen dataclass ``obj`` to a read-only array.

    ``dtypes`` maps field name -> numpy dtype. Every field listed must have the same first
    dimension as ``length_field``; errors name the field and both shapes.
    """
    n = None
    for f in dataclasses.fields(obj):
        if f.name not in dtypes:
            continue
        arr = np.array(getattr(obj, f.name), dtype=dtypes[f.name], copy=True)
        if arr.ndim == 0:
            raise ValueError(f"{type(obj).__name__}.{f.name} must be an array, got a scalar")
        if f.name == length_field:
            n = arr.shape[0]
        arr.setflags(write=False)
        object.__setattr__(obj, f.name, arr)
    assert n is not None, f"{length_field} missing from dtypes"
    ref_shape = getattr(obj, length_field).shape
    for name in dtypes:
        shape = getattr(obj, name).shape
        if shape[0] != n:
            raise ValueError(
                f"{type(obj).__name__}.{name} has shape {shape}, but {length_field} has shape "
                f"{ref_shape}: time must be axis 0 with the same length"
            )


def hold_index(
    t_src_s: npt.ArrayLike, t_s: npt.ArrayLike, *, tolerance_s: float = 0.0
) -> npt.NDArray[np.intp]:
    """Zero-order hold: index of the last source sample at or before each time (``t_src_s``
    sorted), -1 before the first. A sample up to ``tolerance_s`` after a time counts as at it
    (simulated clocks built from sums of steps; PX4 log times are exact: 0)."""
    return np.searchsorted(t_src_s, np.asarray(t_s) + tolerance_s, side="right") - 1


def hold(
    t_src_s: npt.ArrayLike,
    values: npt.NDArray[Any],
    t_s: npt.ArrayLike,
    before: float | bool,
    *,
    tolerance_s: float = 0.0,
) -> npt.NDArray[Any]:
    """``values`` (one per source sample) held at ``t_s``; ``before`` where no sample exists yet
    (see :func:`hold_index`)."""
    idx = hold_index(t_src_s, t_s, tolerance_s=tolerance_s)
    if values.size == 0:
        return np.full(np.shape(t_s), before)
    return np.where(idx >= 0, values[np.maximum(idx, 0)], before)


def sparse_nonzero(mask: npt.ArrayLike) -> tuple[IntArray, IntArray]:
    """``np.nonzero`` of a 2-D bool array, the same indices in the same (row-major) order, for
    masks that are mostly False (a grid's transitions and disarms: a few per column over
    thousands of cycles): the mask is read as 8-byte words and only the non-zero words are
    looked into, about ten times faster at a density of 1e-3 (and a little slower near 5 %)."""
    a = np.ascontiguousarray(mask, dtype=np.bool_)
    if a.ndim != 2:
        raise ValueError(f"sparse_nonzero needs a 2-D array, got shape {a.shape}")
    flat = a.reshape(-1).view(np.uint8)
    head = flat.size - flat.size % 8
    words = np.flatnonzero(flat[:head].view(np.uint64))
    r, c = np.nonzero(flat[:head].reshape(-1, 8)[words])
    idx = np.concatenate([words[r] * 8 + c, np.flatnonzero(flat[head:]) + head])
    rows, cols = np.divmod(idx.astype(np.intp), max(a.shape[1], 1))
    return rows, cols
