"""What the fixed-wing detector's two implementations share (docs/detector.md,
docs/file-formats.md): the filter coefficients, the trigger time, and the output types.

:mod:`fwland.detector.reference` (one cycle at a time, like the firmware) and
:mod:`fwland.detector.fast` (a whole parameter grid at once) both import this module and
never each other, except that the fast form runs the reference as its counted last resort
(:attr:`GridOutput.reference_points`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.arrays import BoolArray, FloatArray
from fwland.core.params import ParamSet

F32 = np.float32

# Filter coefficients x = a*x + b*u (docs/detector.md step 4, FixedwingLandDetector.cpp).
A_XY, B_XY = F32(0.97), F32(0.03)
A_Z, B_Z = F32(0.99), F32(0.01)
A_AS, B_AS = F32(0.95), F32(0.05)
A_ACC, B_ACC = F32(0.8), F32(0.18)  # leaky: DC gain 0.9 (docs/detector.md)
A_ROT, B_ROT = F32(0.95), F32(0.05)
#: matrix::radians: deg * (float(M_PI) / 180.f), all float32.
DEG_TO_RAD_F32 = F32(F32(math.pi) / F32(180.0))


#: docs/file-formats.md output columns, in order.
OUTPUT_COLUMNS = (
    "t_s",
    "landed",
    "landed_raw",
    "f_vxy_m_s",
    "f_vz_m_s",
    "f_airspeed_m_s",
    "f_accel_m_s2",
    "f_rot_rad_s",
    "disarm",
)
FILTER_COLUMNS = OUTPUT_COLUMNS[3:8]


@dataclass(frozen=True)
class DetectorOutput:
    """One detector run; every array has shape ``(n,)`` (docs/file-formats.md output columns).

    ``f_*`` are the float32 filter states after each cycle (as float64). ``disarm`` is True on
    the cycle auto-disarm fires; ``armed`` is the effective armed state the detector used in
    that cycle (the input, or False after an auto-disarm until re-armed).
    """

    t_s: FloatArray
    landed: BoolArray
    landed_raw: BoolArray
    f_vxy_m_s: FloatArray
    f_vz_m_s: FloatArray
    f_airspeed_m_s: FloatArray
    f_accel_m_s2: FloatArray
    f_rot_rad_s: FloatArray
    disarm: BoolArray
    armed: BoolArray
    params: ParamSet | None = None

    def columns(self) -> dict[str, npt.NDArray[Any]]:
        """The docs/file-formats.md output columns in order."""
        return {n: getattr(self, n) for n in OUTPUT_COLUMNS}


@dataclass(frozen=True)
class GridOutput:
    """Detector outputs for many parameter points: arrays ``(n, P)``, column p = ``points[p]``.

    ``reference_points``: how many points the fast form could not solve and re-evaluated with
    the reference (exact either way; a sign of a slow case, 0 on every generated trace).
    """

    points: tuple[ParamSet, ...]
    t_s: FloatArray
    landed: BoolArray
    landed_raw: BoolArray
    disarm: BoolArray
    armed: BoolArray
    reference_points: int = 0

    def point(self, p: int) -> dict[str, npt.NDArray[Any]]:
        """Column ``p`` as a dict of ``(n,)`` arrays."""
        return {k: getattr(self, k)[:, p] for k in ("landed", "landed_raw", "disarm", "armed")}


def trigger_time_s(params: ParamSet) -> float:
    """LNDFW_TRIG_TIME, or the profile's fixed trigger time (px4-1.8, px4-1.11)."""
    fixed = params.profile_data.fixed_trig_time_s
    return fixed if fixed is not None else params["LNDFW_TRIG_TIME"]


#: :func:`point_column`'s name for :func:`trigger_time_s`.
TRIGGER_TIME = "trigger_time_s"
#: the last tuple of points seen with its columns, replaced as one pair (threads may share it)
_last_points: list[tuple[Any, dict[tuple[str, float | None], FloatArray]]] = [((), {})]


def point_column(points: Sequence[ParamSet], name: str, missing: float | None = None) -> FloatArray:
    """``name``'s value at every point, float64 ``(P,)``, read-only (``missing`` where a point's
    profile lacks the parameter; :data:`TRIGGER_TIME`: :func:`trigger_time_s`).

    The columns of the last *tuple* of points are kept: a sweep's worker evaluates one tuple
    for every flight and both airspeed paths, and the lookups per point are otherwise a
    measurable part of an evaluation. Tuples of ParamSets are immutable, so the same object
    always has the same columns.
    """
    memo: dict[tuple[str, float | None], FloatArray] | None = None
    if type(points) is tuple:
        last = _last_points[0]
        if last[0] is not points:
            last = (points, {})
            _last_points[0] = last
        memo = last[1]
        found = memo.get((name, missing))
        if found is not None:
            return found
    values: list[float | None]
    if name == TRIGGER_TIME:
        values = [trigger_time_s(q) for q in points]
    elif missing is None:
        values = [q[name] for q in points]
    else:
        values = [q.get(name, missing) for q in points]
    col = np.array(values, dtype=np.float64)
    col.flags.writeable = False
    if memo is not None:
        memo[(name, missing)] = col
    return col
