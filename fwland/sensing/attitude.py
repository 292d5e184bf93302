"""The estimator's attitude (PX4 ``vehicle_attitude.q``) of a simulated flight.

Pure and seeded (stream ``attitude`` of the run, :mod:`fwland.sensing.config`). Only px4-main's
land detector reads it (its F_acc rotates the body specific force into the earth frame, PX4
PR #28216, docs/profiles.md); the detector-cycle table carries it for every profile.

Model (ours, stated): the true roll, pitch and yaw of the trace plus an estimation error per
axis, the sum of a per-run constant (sigma :data:`TILT_BIAS_DEG` for roll and pitch,
:data:`YAW_BIAS_DEG` for yaw) and a first-order Gauss-Markov wander (sigma
:data:`TILT_WANDER_DEG`, correlation time :data:`WANDER_TAU_S`, all three axes), then the
Hamilton quaternion body FRD -> NED of those 3-2-1 Euler angles, normalised. A tilt error of
0.2 deg is what an accelerometer bias of 0.034 m/s^2 does to a tilt estimate, the order of
the IMU model's residual bias (0.05 m/s^2, :class:`~fwland.sensing.config.SensorConfig`); yaw
is observed worse (magnetometer, GNSS course) but does not change a horizontal norm. The
error of the earth-frame specific force at rest is about ``g`` times the tilt error (0.034
m/s^2 per 0.2 deg), small against every LNDFW_XYACC_MAX value (at least 2 m/s^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fwland.core.arrays import BoolArray, FloatArray
from fwland.core.trace import Trace
from fwland.sensing.config import stream
from fwland.sensing.sensors import ar1

#: Per-run constant roll and pitch error, 1 sigma (deg).
TILT_BIAS_DEG = 0.2
#: Per-run constant yaw error, 1 sigma (deg).
YAW_BIAS_DEG = 2.0
#: Gauss-Markov wander of each angle, 1 sigma (deg), and its correlation time (s).
TILT_WANDER_DEG = 0.1
WANDER_TAU_S = 2.0


@dataclass(frozen=True)
class AttitudeEstimate:
    """The estimated attitude at the trace's sample times: ``q`` (4, n), Hamilton, body FRD ->
    NED, ``q[0]`` the real part (PX4's ``vehicle_attitude.q``), and ``received`` (n,)."""

    q: FloatArray
    received: BoolArray


def euler_to_quaternion(
    roll_rad: FloatArray, pitch_rad: FloatArray, yaw_rad: FloatArray
) -> FloatArray:
    """Hamilton quaternions (4, n) body FRD -> NED of 3-2-1 Euler angles (PX4 ``Quatf(Eulerf)``)."""
    cr, sr = np.cos(roll_rad / 2), np.sin(roll_rad / 2)
    cp, sp = np.cos(pitch_rad / 2), np.sin(pitch_rad / 2)
    cy, sy = np.cos(yaw_rad / 2), np.sin(yaw_rad / 2)
    q = np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        dtype=np.float64,
    )
    return np.asarray(q / np.linalg.norm(q, axis=0), dtype=np.float64)


def simulate_attitude(trace: Trace, *, seed: int) -> AttitudeEstimate:
    """The estimator's attitude of one run (module docstring), published from the first sample."""
    n = trace.n
    g = stream(seed, trace, "attitude")
    bias = np.radians([TILT_BIAS_DEG, TILT_BIAS_DEG, YAW_BIAS_DEG]) * g.standard_normal(3)
    white = g.standard_normal((3, n))
    dt = trace.dt_s if n > 1 else 0.01
    phi = math.exp(-dt / WANDER_TAU_S)
    drive = white * math.sqrt(1.0 - phi * phi)
    drive[:, 0] = white[:, 0]  # start in the stationary distribution
    wander = math.radians(TILT_WANDER_DEG) * ar1(drive, phi)
    err = bias[:, None] + wander
    q = euler_to_quaternion(
        np.asarray(trace.roll_rad) + err[0],
        np.asarray(trace.pitch_rad) + err[1],
        np.asarray(trace.yaw_rad) + err[2],
    )
    return AttitudeEstimate(q, np.ones(n, dtype=np.bool_))
