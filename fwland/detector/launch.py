"""Fixed-wing launch detection for hand / catapult launches (SPEC 4, px4-1.18).

PX4 ``LaunchDetector``: while WAITING_FOR_LAUNCH, every sample with acceleration above
FW_LAUN_AC_THLD adds ``dt`` to a float32 counter, any sample at or below it resets the counter;
when the counter exceeds FW_LAUN_AC_T the state advances to LAUNCH_DETECTED_DISABLED_MOTOR
(FW_LAUN_MOT_DEL > 0) or FLYING. In the motor-delay state a second counter runs until it
exceeds FW_LAUN_MOT_DEL. ``dt`` is the local-position interval clamped to [0.01, 0.05] s
(``MIN_AUTO_TIMESTEP`` / ``MAX_AUTO_TIMESTEP`` of the position controller); the first sample,
which has no predecessor, gets the upper clamp 0.05 s like PX4's first call.

Float32 detail (SPEC 4): at exactly 100 Hz with FW_LAUN_AC_T = 0.05 the counter after five
samples of 0.01f is 0.049999997f, not above 0.05f, so six samples are needed.

The detector only runs armed, in auto takeoff, with FW_LAUN_DETCN_ON = 1 (``active``); when it
is not active it is reset to WAITING. The state reported for sample k is the state after
processing sample k (what the land detector reads in the same cycle).

:func:`push_detected_s` is the same rule in closed form for one push of constant acceleration,
for the simulated vehicle's own launch detector (which starts its motor). Sampled at 100 Hz from
the push's start, :func:`launch_states` detects the push on the same sample at PX4's default
FW_LAUN_AC_T and within one sample otherwise (the float32 counter; see
``tests/unit/test_detector_launch.py``).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from fwland.core.params import ParamSet

WAITING_FOR_LAUNCH = 0
LAUNCH_DETECTED_DISABLED_MOTOR = 1
FLYING = 2

DT_MIN_S = 0.01  # PX4 FixedwingPositionControl MIN_AUTO_TIMESTEP
DT_MAX_S = 0.05  # PX4 FixedwingPositionControl MAX_AUTO_TIMESTEP


def _dt32(t_s: npt.NDArray[np.float64]) -> list[np.float32]:
    t_us = np.round(np.asarray(t_s, dtype=np.float64) * 1e6).astype(np.int64)
    dt = np.empty(t_us.shape, dtype=np.float32)
    dt[0] = DT_MAX_S
    dt[1:] = (t_us[1:] - t_us[:-1]).astype(np.float32) * np.float32(1e-6)
    return list(np.clip(dt, np.float32(DT_MIN_S), np.float32(DT_MAX_S)))


def push_detected_s(accel_m_s2: float, duration_s: float, params: ParamSet) -> float:
    """When a push of constant acceleration ``accel_m_s2`` (norm, m/s^2) lasting ``duration_s``
    is detected as a launch, in s after it starts; ``inf`` if never.

    The counter grows only while the acceleration is above FW_LAUN_AC_THLD and the launch is
    detected once it exceeds FW_LAUN_AC_T: after FW_LAUN_AC_T, if the push is stronger than the
    threshold and lasts longer than that. (Float64 here; the firmware compares float32.)
    """
    ac_t = params["FW_LAUN_AC_T"]
    if not accel_m_s2 > params["FW_LAUN_AC_THLD"] or not duration_s > ac_t:
        return math.inf
    return ac_t


def launch_states(
    t_s: npt.ArrayLike,
    accel_norm_m_s2: npt.ArrayLike,
    active: npt.ArrayLike,
    params: ParamSet,
) -> npt.NDArray[np.int8]:
    """Launch-detection state after each sample (0 waiting, 1 motor delay, 2 flying).

    ``t_s``, ``accel_norm_m_s2`` (norm of the kinematic acceleration, gravity removed) and
    ``active`` have shape ``(n,)``. Samples where ``active`` is False report WAITING (reset).
    """
    t = np.asarray(t_s, dtype=np.float64)
    acc = np.asarray(accel_norm_m_s2, dtype=np.float64).astype(np.float32)
    act = np.asarray(active, dtype=np.bool_)
    n = t.shape[0]
    out = np.zeros(n, dtype=np.int8)
    if n == 0:
        return out
    thld = np.float32(params["FW_LAUN_AC_THLD"])
    ac_t = np.float32(params["FW_LAUN_AC_T"])
    mot_del = np.float32(params["FW_LAUN_MOT_DEL"])
    state, counter, motor_counter = WAITING_FOR_LAUNCH, np.float32(0), np.float32(0)
    for k, dt in enumerate(_dt32(t)):
        if not act[k]:
            state, counter, motor_counter = WAITING_FOR_LAUNCH, np.float32(0), np.float32(0)
        elif state == WAITING_FOR_LAUNCH:
            if acc[k] > thld:
                counter = np.float32(counter + dt)
                if counter > ac_t:
                    state = LAUNCH_DETECTED_DISABLED_MOTOR if mot_del > 0 else FLYING
            else:
                counter = np.float32(0)
        elif state == LAUNCH_DETECTED_DISABLED_MOTOR:
            motor_counter = np.float32(motor_counter + dt)
            if motor_counter > mot_del:
                state = FLYING
        out[k] = state
    return out


def launch_waiting(
    t_s: npt.ArrayLike,
    accel_norm_m_s2: npt.ArrayLike,
    active: npt.ArrayLike,
    params: ParamSet,
) -> npt.NDArray[np.bool_]:
    """The ``launch_waiting`` detector input (SPEC 9.1): active and still WAITING_FOR_LAUNCH.

    All False when FW_LAUN_DETCN_ON = 0 or the profile has no launch detection (no clamp).
    """
    n = np.asarray(t_s).shape[0]
    if "FW_LAUN_DETCN_ON" not in params or params["FW_LAUN_DETCN_ON"] < 0.5:
        return np.zeros(n, dtype=np.bool_)
    act = np.asarray(active, dtype=np.bool_)
    states = launch_states(t_s, accel_norm_m_s2, act, params)
    return np.asarray(act & (states == WAITING_FOR_LAUNCH))
