"""PX4's generic Hysteresis (``src/lib/hysteresis``), scalar and array form (docs/detector.md).

State ``S``, requested state ``R``, request time ``t_req``. On ``update(new, now)``: if
``new != S`` and ``new != R`` then ``R = new, t_req = now``; if ``new == S`` then ``R = S``.
Then if ``R != S`` and ``now >= t_req + delay(S)`` the state becomes ``R``, where
``delay(True)`` is the time to leave True and ``delay(False)`` the time to leave False.
Times are integer microseconds like PX4's ``hrt_abstime`` (docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fwland.core.arrays import BoolArray, IntArray


def seconds_to_us(value_s: float) -> int:
    """PX4's ``param.get() * 1_s``: float32 product, truncated to ``hrt_abstime``.

    ``float * uint64`` promotes to float in C, so the delay is ``(uint64)(f32(v) * 1e6f)``.
    Negative delays do not occur in PX4 (callers gate them); they clamp to 0 here.
    """
    product = np.float32(value_s) * np.float32(1e6)
    return max(int(product), 0)


def seconds_to_us_array(values_s: npt.ArrayLike) -> IntArray:
    """:func:`seconds_to_us` of every element (finite values, as parameters are), int64."""
    product = np.asarray(values_s, dtype=np.float64).astype(np.float32) * np.float32(1e6)
    return np.maximum(product.astype(np.int64), 0)


@dataclass
class Hysteresis:
    """Scalar PX4 Hysteresis (mutable: the state is intrinsic, DESIGN rule 12).

    ``time_from_true_us`` is the delay to leave True, ``time_from_false_us`` to leave False.
    """

    state: bool
    time_from_true_us: int = 0
    time_from_false_us: int = 0
    requested: bool | None = None
    t_request_us: int = 0

    def __post_init__(self) -> None:
        if self.requested is None:
            self.requested = self.state

    def set_hysteresis_time_from(self, from_state: bool, delay_us: int) -> None:
        """Set the delay for leaving ``from_state`` (PX4 ``set_hysteresis_time_from``)."""
        if from_state:
            self.time_from_true_us = int(delay_us)
        else:
            self.time_from_false_us = int(delay_us)

    def set_state_and_update(self, new_state: bool, now_us: int) -> bool:
        """Feed one sample at ``now_us``; returns the (possibly changed) state."""
        if new_state != self.state:
            if new_state != self.requested:
                self.requested = new_state
                self.t_request_us = now_us
        else:
            self.requested = self.state
        return self.update(now_us)

    def update(self, now_us: int) -> bool:
        """Apply a pending request whose delay has elapsed."""
        if self.requested != self.state:
            delay = self.time_from_true_us if self.state else self.time_from_false_us
            if now_us >= self.t_request_us + delay:
                self.state = bool(self.requested)
        return self.state


def last_false_index(values: BoolArray) -> IntArray:
    """Index of the last False at or before each row along axis 0 (-1 when none yet).

    Works on ``(n,)`` and ``(n, P)`` arrays.
    """
    n = values.shape[0]
    idx = np.arange(n, dtype=np.int64).reshape((n,) + (1,) * (values.ndim - 1))
    marks = np.where(values, np.int64(-1), idx)
    return np.maximum.accumulate(marks, axis=0)


def earliest_elapsed_index(t_us: IntArray, delay_us: int) -> IntArray:
    """For each row k, the last index j <= k with ``t_us[j] + delay_us <= t_us[k]``, at least 0.

    With it, "a run of True that started at row s has lasted ``delay_us`` at row k" is
    ``s <= earliest_elapsed_index[k]`` (see :func:`rise_delayed`).
    """
    j = np.searchsorted(t_us, t_us - np.int64(delay_us), side="right") - 1
    j = np.minimum(j, np.arange(t_us.shape[0]))  # equal timestamps: never look ahead of k
    return np.maximum(j, 0).astype(np.int64)


def rise_delayed(values: BoolArray, t_us: IntArray, delay_us: npt.ArrayLike) -> BoolArray:
    """Array form of a Hysteresis with delay 0 for True -> False, starting in state True.

    This is the landed hysteresis (docs/detector.md step 7): output True when ``values`` has been
    True in every row of the current run for at least ``delay_us``, or when the run is the initial
    one (the state starts True). ``values`` is ``(n,)`` or ``(n, P)``; ``delay_us`` a scalar or
    ``(P,)``. Returns the same shape as ``values``.
    """
    last_false = last_false_index(values)
    delays = np.atleast_1d(np.asarray(delay_us, dtype=np.int64))
    if values.ndim == 1 or delays.size == 1:
        e = earliest_elapsed_index(t_us, int(delays.flat[0]))
        e = e if values.ndim == 1 else e[:, None]
        return np.asarray(last_false < e)
    out = np.empty(values.shape, dtype=np.bool_)
    for d in np.unique(delays):
        cols = np.flatnonzero(delays == d)
        out[:, cols] = last_false[:, cols] < earliest_elapsed_index(t_us, int(d))[:, None]
    return out


def hysteresis_reference(
    values: BoolArray, t_us: IntArray, init: bool, from_true_us: int, from_false_us: int
) -> BoolArray:
    """Run the scalar :class:`Hysteresis` over a ``(n,)`` sequence (for tests and checks)."""
    h = Hysteresis(init, from_true_us, from_false_us)
    return np.array(
        [h.set_state_and_update(bool(v), int(t)) for v, t in zip(values, t_us, strict=True)],
        dtype=np.bool_,
    )
