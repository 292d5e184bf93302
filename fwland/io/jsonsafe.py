"""The one conversion of fwland's values to JSON (``events.json``, sidecars, the run store).

:func:`json_safe` turns numpy scalars and arrays, tuples, sets (sorted), paths and mappings into
plain JSON values, recursively. Report sidecars and ``events.json`` want ``null`` for a missing
number (``finite_only=True``: nan and inf become ``None``); the run store keeps every float
exactly, NaN and inf included (``finite_only=False``, written with ``allow_nan``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

#: The element types a list of which is already JSON (each converts to itself; floats only
#: need the non-finite check). A run record is mostly such lists, one per metric and path.
_PLAIN_TYPES = frozenset({float, int, bool, str, type(None)})


def json_safe(obj: Any, *, finite_only: bool = True) -> Any:
    """``obj`` as plain JSON types (see the module docstring); unknown types are left as they
    are, so ``json.dumps`` names them in its error."""
    t = type(obj)
    if t is list or t is tuple:
        types = set(map(type, obj))
        if types <= _PLAIN_TYPES:
            # a flat list of plain values: the general path's result, without its recursion
            if not finite_only or float not in types or _sum_is_finite(obj, types):
                return list(obj)
            return [None if type(v) is float and not math.isfinite(v) else v for v in obj]
    if isinstance(obj, Mapping):
        return {str(k): json_safe(v, finite_only=finite_only) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v, finite_only=finite_only) for v in obj]
    if isinstance(obj, set | frozenset):
        return sorted(json_safe(v, finite_only=finite_only) for v in obj)
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist(), finite_only=finite_only)
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and finite_only and not math.isfinite(obj):
        return None
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


def _sum_is_finite(values: list[Any] | tuple[Any, ...], types: set[type]) -> bool:
    """True only if every value is a finite number (a nan or inf makes the sum non-finite; a
    sum that overflows, or a str or None among them, says False and takes the slow path)."""
    if not types <= {float, int, bool}:
        return False
    try:
        return math.isfinite(sum(values))
    except OverflowError:
        return False
