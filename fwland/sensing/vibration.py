"""IMU vibration (docs/sensors.md): what a running motor and a rough ground do to the IMU, and the
measure used on real logs and on simulated IMUs alike. Pure numpy.

The model (:class:`fwland.core.trace.Vibration`, one per run, set by the simulator from the
airframe and the surface) gives the vibration's RMS after PX4's 30 Hz low-pass, per sample, from
the motor's throttle and, while on the ground, the ground speed:

- motor: ``motor_m_s2 * throttle ** motor_exponent``, horizontal (x and y together) and vertical
  alike;
- ground (rolling or sliding): ``ground_*_m_s2 * (1 - exp(-groundspeed / ground_speed_scale_m_s))``;
- the two add in quadrature; the gyro gets ``gyro_rad_s_per_m_s2`` times the 3-axis accel RMS.

The sensor model (:func:`fwland.sensing.sensors.simulate_imu`) turns the RMS into white noise at
the trace rate scaled so that it has that RMS *after* the low-pass (:func:`prefilter_gain`) and
adds it before the filter, so the detector's F_acc sees the vibration filtered as PX4 filters it.
The white noise is a simplification: the real log's spectrum (bundled F-16 log) is broadband from
1 Hz to the filter's cut-off on the ground; the detector thresholds the norm of x and y, whose mean
depends on the RMS rather than the spectrum.

:func:`highpass_rms_m_s2` is the measure (RMS of a signal minus its centred 1 s moving average)
applied to the real log and to simulated flights (``fwland.study.calibration``).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from fwland.core.arrays import FloatArray
from fwland.core.trace import Vibration

#: Width of the moving average removed before taking the vibration RMS (s).
VIBRATION_WINDOW_S = 1.0


def vibration_rms_m_s2(
    vib: Vibration | None,
    throttle: npt.ArrayLike,
    groundspeed_m_s: npt.ArrayLike,
    on_ground: npt.ArrayLike,
) -> tuple[FloatArray, FloatArray]:
    """Horizontal and vertical vibration RMS (m/s^2, after the low-pass) per sample, ``(n,)``."""
    thr = np.clip(np.asarray(throttle, dtype=np.float64), 0.0, 1.0)
    gs = np.asarray(groundspeed_m_s, dtype=np.float64)
    if vib is None:
        z = np.zeros(thr.shape)
        return z, z.copy()
    motor = vib.motor_m_s2 * thr**vib.motor_exponent
    rough = np.where(
        np.asarray(on_ground, dtype=bool),
        -np.expm1(-np.maximum(gs, 0.0) / vib.ground_speed_scale_m_s),
        0.0,
    )
    h = np.sqrt(motor * motor + (vib.ground_horizontal_m_s2 * rough) ** 2)
    v = np.sqrt(motor * motor + (vib.ground_vertical_m_s2 * rough) ** 2)
    return h, v


def vibration_rms_sample_m_s2(
    vib: Vibration | None, throttle: float, groundspeed_m_s: float, on_ground: bool
) -> tuple[float, float]:
    """:func:`vibration_rms_m_s2` for one sample (scalars, for the simulator's online IMU; equal
    to the array form up to the last bit of ``exp``)."""
    if vib is None:
        return 0.0, 0.0
    thr = 0.0 if throttle < 0.0 else 1.0 if throttle > 1.0 else throttle
    motor = vib.motor_m_s2 * thr**vib.motor_exponent
    rough = (
        -math.expm1(-max(groundspeed_m_s, 0.0) / vib.ground_speed_scale_m_s) if on_ground else 0.0
    )
    h = math.sqrt(motor * motor + (vib.ground_horizontal_m_s2 * rough) ** 2)
    v = math.sqrt(motor * motor + (vib.ground_vertical_m_s2 * rough) ** 2)
    return h, v


def prefilter_gain(h: FloatArray) -> float:
    """White noise of unit standard deviation filtered by impulse response ``h`` has RMS
    ``sqrt(sum h^2)``: this is the factor that makes a target RMS after the filter."""
    return 1.0 / math.sqrt(float(np.sum(np.asarray(h) ** 2)))


def moving_average(x: npt.ArrayLike, n: int) -> FloatArray:
    """Centred moving average over ``n`` samples (shorter at the ends, never padded)."""
    a = np.asarray(x, dtype=np.float64)
    if a.size == 0:
        return a.copy()
    n = max(1, min(int(n), a.size))
    c = np.concatenate([[0.0], np.cumsum(a)])
    i = np.arange(a.size)
    lo = np.maximum(i - n // 2, 0)
    hi = np.minimum(lo + n, a.size)
    lo = np.maximum(hi - n, 0)
    return np.asarray((c[hi] - c[lo]) / (hi - lo), dtype=np.float64)


def highpass_rms_m_s2(
    t_s: npt.ArrayLike,
    *axes: npt.ArrayLike,
    mask: npt.ArrayLike | None = None,
    window_s: float = VIBRATION_WINDOW_S,
) -> float:
    """RMS of the vector of ``axes`` minus their centred ``window_s`` moving averages,
    ``sqrt(mean(sum_k (x_k - avg_k)^2))``, over the samples where ``mask`` is true.

    With the x and y specific force this is the horizontal vibration of docs/sensors.md; the
    averages are taken over the whole signal before masking (a phase's edges see its
    neighbours, like the moving average of a continuous log).
    """
    t = np.asarray(t_s, dtype=np.float64)
    if t.size < 2:
        return math.nan
    n = max(1, round(window_s / float(np.median(np.diff(t)))))
    sel = np.ones(t.size, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    if not sel.any():
        return math.nan
    total = np.zeros(int(sel.sum()))
    for x in axes:
        a = np.asarray(x, dtype=np.float64)
        total += (a - moving_average(a, n))[sel] ** 2
    return float(np.sqrt(np.mean(total)))
