"""How numbers are written in fwland's CSV files, by name, in one place (DESIGN rule 11).

Each file keeps its own, stable format; the formats differ on purpose:

=====================  ============================================  ==============================
name                   files                                         text
=====================  ============================================  ==============================
:func:`exact_cells`    ``detector_inputs.csv`` (fly, replay)         shortest round-trip float64
:data:`FIXED_6`        ``trace.csv``; ``t_s`` of ``fwland detect``   ``%.6f`` (microseconds)
:data:`FLOAT32_9`      filter states of ``fwland detect``            ``%.9g`` (round-trips float32)
:func:`replay_cells`   ``replay.csv``                                ``t_s`` ``.6f``, else ``.7g``
:func:`replay_cell`    ``grid.csv`` of a replay                      ``*_s`` ``.6f``, else ``.6g``
:func:`fmt_metric`     sweep reports: metrics                        4 decimals, ``nan``, ``inf``
:func:`fmt_value`      sweep reports: parameter and draw values      ``%.6g``, bools 0/1
:func:`fmt_int`        sweep reports: counts and flags               whole numbers
=====================  ============================================  ==============================

Booleans are ``1``/``0`` everywhere (:func:`bool_cells`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

#: Fixed 6 decimals: times to the microsecond, ``trace.csv`` floats.
FIXED_6 = "%.6f"
#: 9 significant digits: enough to read a float32 back bit for bit.
FLOAT32_9 = "%.9g"
#: Booleans as whole numbers (``np.savetxt`` of ``trace.csv``).
BOOL_INT = "%d"
#: Sweep reports: metrics with 4 decimals, parameter and draw values with 6 significant digits.
METRIC_FORMAT = "{:.4f}"
VALUE_FORMAT = "{:.6g}"


def bool_cells(values: npt.NDArray[Any]) -> list[str]:
    """``1``/``0`` per element."""
    return np.where(values, "1", "0").tolist()


def exact_cells(values: npt.NDArray[Any]) -> list[str]:
    """Shortest text that reads back as the same float64 (``repr``)."""
    return [repr(v) for v in values.astype(np.float64).tolist()]


def printf_cells(values: npt.NDArray[Any], fmt: str) -> list[str]:
    """``fmt % x`` per element as float64 (``nan``/``inf`` spelled by Python)."""
    return [fmt % v for v in values.astype(np.float64).tolist()]


def replay_cells(name: str, values: npt.NDArray[Any]) -> list[str]:
    """A ``replay.csv`` column: booleans 0/1, ``t_s`` (and a multicopter replay's
    ``t_boot_s``) to the microsecond, other floats with 7 significant digits, any non-finite
    value ``nan``."""
    a = np.asarray(values)
    if a.dtype == np.bool_:
        return ["1" if x else "0" for x in a.tolist()]
    spec = ".6f" if name in ("t_s", "t_boot_s") else ".7g"
    return ["nan" if not math.isfinite(x) else format(x, spec) for x in a.astype(float).tolist()]


def replay_cell(name: str, value: Any) -> str:
    """A ``grid.csv`` cell of a replay: times (``*_s``) to the microsecond, other floats with 6
    significant digits, non-finite ``nan``; anything else as ``str``."""
    if isinstance(value, float):
        spec = ".6f" if name.endswith("_s") else ".6g"
        return "nan" if not math.isfinite(value) else format(value, spec)
    return str(value)


def fmt_metric(x: Any) -> str:
    """A metric value: fixed 4 decimals, ``nan``, ``inf``, ``-inf``."""
    v = float(x)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    text = METRIC_FORMAT.format(v)
    return text[1:] if text == "-0.0000" else text  # tiny negatives round to 0, unsigned


def fmt_value(x: Any) -> str:
    """A parameter or draw value: bool -> 0/1, str as is, numbers ``%.6g``."""
    if isinstance(x, bool | np.bool_):
        return "1" if x else "0"
    if isinstance(x, str):
        return x
    if x is None:
        return ""
    v = float(x)
    if math.isnan(v):
        return "nan"
    return VALUE_FORMAT.format(v + 0.0)


def fmt_int(x: Any) -> str:
    """A count or flag (floats holding integers allowed); nan -> ``nan``."""
    v = float(x)
    return "nan" if math.isnan(v) else str(round(v))
