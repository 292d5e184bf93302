"""Helpers for the read-only, shape-checked array structs (DESIGN rule 4)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np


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
