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


def json_safe(obj: Any, *, finite_only: bool = True) -> Any:
    """``obj`` as plain JSON types (see the module docstring); unknown types are left as they
    are, so ``json.dumps`` names them in its error."""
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
