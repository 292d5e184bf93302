"""The simulated vehicle's own launch detector (docs/autodisarm-and-launch.md): what starts the
motor of a hand launch with FW_LAUN_DETCN_ON = 1.

PX4 runs launch detection in the fixed-wing mode manager at 50 Hz on the norm of the estimator's
kinematic acceleration (FixedWingModeManager.cpp @69f9b205). The simulator does the same, while
it flies, on the numbers the sensor stage will produce for the same run: the IMU of
:class:`fwland.sensing.sensors.OnlineImu` (the run's seeded noise and vibration streams, the
30 Hz low-pass, the default :class:`~fwland.sensing.config.SensorConfig`) rotated to NED plus
gravity (:func:`fwland.sensing.sensors.kinematic_accel_norm`), every other control step, through
:func:`fwland.detector.launch.launch_states` with PX4's default FW_LAUN_AC_THLD / FW_LAUN_AC_T
and the drawn FW_LAUN_MOT_DEL. The sensor stage's ``launch_waiting``
(:func:`fwland.sensing.cycles.build_detector_inputs`) therefore ends on the same cycle, unless a
sweep changes FW_LAUN_* (the flights keep PX4's defaults) or the two forms of the 30 Hz filter
differ in the last bit at the threshold.
"""

from __future__ import annotations

import math

import numpy as np

from fwland.core.params import ParamSet, make_params
from fwland.core.trace import RunKey, Vibration
from fwland.detector import launch
from fwland.sensing.config import SensorConfig
from fwland.sensing.sensors import OnlineImu, kinematic_accel_norm


def vehicle_launch_params(motor_delay_s: float) -> ParamSet:
    """The flown vehicle's launch parameters: PX4's defaults, detection on, the drawn delay."""
    return make_params(overrides={"FW_LAUN_DETCN_ON": 1.0, "FW_LAUN_MOT_DEL": motor_delay_s})


class VehicleLaunch:
    """Feed every recorded sample (:meth:`push`), ask at the launch detector's rate
    (:meth:`check`); ``t_flying_s`` is when it reached FLYING (the motor runs), nan before."""

    def __init__(
        self,
        key: RunKey,
        n: int,
        fs_hz: float,
        vibration: Vibration | None,
        params: ParamSet,
    ) -> None:
        self.imu = OnlineImu(key.seed, key, n, SensorConfig(), vibration, fs_hz)
        self.params = params
        self.threshold = params["FW_LAUN_AC_THLD"]
        self.t: list[float] = []
        self.acc: list[float] = []
        self.start = 0  # index of the last sample at or below the threshold (window start)
        self.state = launch.WAITING_FOR_LAUNCH
        self.t_detected_s = math.nan
        self.t_flying_s = math.nan

    def push(
        self, f_xyz: tuple[float, float, float], throttle: float, gs: float, on_ground: bool
    ) -> None:
        """One recorded sample: true specific force (body FRD, m/s^2), throttle, ground speed."""
        self.imu.push(f_xyz, throttle, gs, on_ground)

    def check(self, t_s: float, roll: float, pitch: float, yaw: float) -> int:
        """One launch-detector step at ``t_s`` (the newest pushed sample): returns the state."""
        if self.state == launch.FLYING:
            return self.state
        acc = float(kinematic_accel_norm(self.imu.filtered(), roll, pitch, yaw))
        self.t.append(t_s)
        self.acc.append(acc)
        k = len(self.t) - 1
        if self.state == launch.WAITING_FOR_LAUNCH and not acc > self.threshold:
            self.start = k  # the counter resets here: the state depends only on what follows
            return self.state
        window = slice(self.start, k + 1)
        states = launch.launch_states(
            np.asarray(self.t[window]),
            np.asarray(self.acc[window]),
            np.ones(k + 1 - self.start, dtype=bool),
            self.params,
        )
        state = int(states[-1])
        if state != launch.WAITING_FOR_LAUNCH and math.isnan(self.t_detected_s):
            self.t_detected_s = t_s
        if state == launch.FLYING:
            self.t_flying_s = t_s
        self.state = state
        return state
