"""The pilots of the approach, runway-takeoff, loiter and ground-wind families
(docs/scenarios.md); the hand launch is in :mod:`fwland.sim.pilot_hand`. Each sets its commands
from the true state once per control step.
"""

from __future__ import annotations

import math

from fwland.sim.pilot import FLARE_TIME_S, Gains, Pilot, State, clip, wrap


class ApproachPilot(Pilot):
    """Glide path to a touchdown point at the origin along ``course_rad``, flare, rollout."""

    def __init__(
        self,
        gains: Gains,
        dt_s: float,
        *,
        course_rad: float,
        glide_slope_rad: float,
        approach_speed_m_s: float,
        flare_height_m: float,
        touchdown_sink_m_s: float,
        pitch_limits_rad: tuple[float, float],
        wheels: bool,
    ) -> None:
        super().__init__(gains, dt_s)
        self.course = course_rad
        self.cos_c, self.sin_c = math.cos(course_rad), math.sin(course_rad)
        self.tan_gs = math.tan(glide_slope_rad)
        self.va_ref = approach_speed_m_s
        self.flare_h = flare_height_m
        self.td_sink = touchdown_sink_m_s
        self.pitch_lo, self.pitch_hi = pitch_limits_rad
        self.wheels = wheels
        self.phase = "glide"
        self._vd_flare0 = 0.0
        self._h_flare0 = flare_height_m
        self._thr_flare0 = 0.0

    def update(self, s: State) -> None:
        if s.on_ground or self.phase == "ground":
            self.phase = "ground"
            self.ground(self.wheels)
            return
        along = s.north_m * self.cos_c + s.east_m * self.sin_c
        cross = -s.north_m * self.sin_c + s.east_m * self.cos_c
        gs = math.hypot(s.vn, s.ve)
        chi_ref = self.course - clip(self.g.k_track * cross, -0.5, 0.5)
        if self.phase == "glide" and s.h_lc_m < max(self.flare_h, FLARE_TIME_S * s.vd):
            self.phase = "flare"
            self._vd_flare0 = max(s.vd, self.td_sink)
            self._h_flare0 = max(s.h_lc_m, 0.1)
            self._thr_flare0 = self.throttle
        if self.phase == "glide":
            h_ref = max(-along * self.tan_gs, 0.0)
            vd_ref = gs * self.tan_gs - self.g.k_h * (h_ref - s.h_m)
            theta_ref = self.tecs(vd_ref, self.va_ref, s)
            phi_ref = self.bank_for_course(chi_ref, s.vn, s.ve)
        else:
            frac = clip(s.h_lc_m / self._h_flare0, 0.0, 1.0)
            vd_ref = self.td_sink + (self._vd_flare0 - self.td_sink) * frac
            err = s.vd - vd_ref
            self._vz_i = clip(
                self._vz_i + self.g.kp_flare * err * self.dt * 4.0, self.pitch_lo, self.pitch_hi
            )
            theta_ref = clip(self._vz_i + self.g.kp_flare * err, self.pitch_lo, self.pitch_hi)
            # alpha protection: never pitch the wing into the stall to arrest the sink
            theta_ref = min(theta_ref, self.pitch_ceiling(s))
            self.throttle = self._thr_flare0 * frac * frac  # fade out by touchdown
            phi_ref = 0.0
        self.pitch_to(theta_ref, s.theta, s.q)
        self.roll_to(phi_ref, s.phi, s.p, s.r)


class LoiterPilot(Pilot):
    """A constant-bank orbit (``bank_rad`` != 0, + right) or a straight leg on ``course_rad``,
    at ``airspeed_m_s``, level or descending. The orbit is flown at constant bank, i.e. a circle
    in the air mass: the wind drifts it, and the ground speed swings between airspeed minus and
    plus the wind around it (PX4 flies a circle over the ground, with more bank downwind)."""

    def __init__(
        self,
        gains: Gains,
        dt_s: float,
        *,
        course_rad: float,
        airspeed_m_s: float,
        start_height_m: float,
        descent_rate_m_s: float,
        bank_rad: float = 0.0,
        floor_m: float = 15.0,
    ) -> None:
        super().__init__(gains, dt_s)
        self.course = course_rad
        self.va_ref = airspeed_m_s
        self.h0 = start_height_m
        self.rate = descent_rate_m_s
        self.floor = floor_m
        self.bank = bank_rad
        self.phase = "loiter"

    def update(self, s: State) -> None:
        h_ref = max(self.h0 - self.rate * s.t_s, self.floor)
        vd_ff = self.rate if h_ref > self.floor else 0.0
        vd_ref = clip(vd_ff - 0.3 * (h_ref - s.h_m), -3.0, 5.0)
        theta_ref = self.tecs(vd_ref, self.va_ref, s)
        # roll into the orbit over the first 2 s (the run starts wings level)
        phi_ref = self.bank * min(s.t_s / 2.0, 1.0) if self.bank != 0.0 else None
        if phi_ref is None:
            phi_ref = self.bank_for_course(self.course, s.vn, s.ve)
        self.pitch_to(theta_ref, s.theta, s.q)
        self.roll_to(phi_ref, s.phi, s.p, s.r)


class RunwayTakeoffPilot(Pilot):
    """PX4's runway takeoff (RunwayTakeoff.cpp @d7bc2a8b, docs/scenarios.md): armed and idle on
    the runway until ``t_start_s``; then the throttle ramps to full over ``ramp_time_s``
    (THROTTLE_RAMP), the ground roll holds the runway heading with nose wheel and rudder and
    the wings level (CLAMPED_TO_RUNWAY) until the airspeed reaches ``rotation_airspeed_m_s``,
    then rotation to the climb pitch and a full-throttle climb-out (CLIMBOUT) to
    ``clearance_height_m``, then level flight at cruise speed (FLYING).

    ``t_clamp_off_s``: when the runway clamp ended (the rotation airspeed was reached; PX4's
    land detector holds "landed" from the takeoff start until then). ``failed``: back on the
    ground for more than 1 s after lift-off (or never lifted off, :mod:`fwland.sim.record`).
    """

    def __init__(
        self,
        gains: Gains,
        dt_s: float,
        *,
        heading_rad: float,
        t_start_s: float,
        ramp_time_s: float,
        rotation_airspeed_m_s: float,
        clearance_height_m: float,
        cruise_speed_m_s: float,
        max_throttle: float,
        climb_pitch_rad: float,
    ) -> None:
        super().__init__(gains, dt_s)
        self.heading = heading_rad
        self.t_start = t_start_s
        self.ramp = ramp_time_s
        self.v_rot = rotation_airspeed_m_s
        self.clearance = clearance_height_m
        self.cruise = cruise_speed_m_s
        self.max_throttle = max_throttle
        self.climb_pitch = climb_pitch_rad
        self.phase = "idle"
        self.t_clamp_off_s = math.nan
        self.airborne_seen = False
        self.failed = False
        self._ground_since = math.nan
        self._h_ground = math.nan

    def _steer(self, s: State) -> None:
        err = wrap(self.heading - s.psi)
        self.steer = clip(2.0 * err - 0.3 * s.r, -1.0, 1.0)
        self.rudder = clip(-1.5 * err + 0.3 * s.r, -1.0, 1.0)  # +rudder = nose left
        self.aileron = clip(self.g.kp_roll * (0.0 - s.phi) - self.g.kd_roll * s.p, -1.0, 1.0)

    def update(self, s: State) -> None:
        t = s.t_s
        if math.isnan(self._h_ground):
            self._h_ground = s.h_m
        if self.phase == "idle":
            self.ground(True)
            if t < self.t_start:
                return
            self.phase = "ramp"
        if not s.on_ground:
            self.airborne_seen = True
            self._ground_since = math.nan
        elif self.airborne_seen:
            # back on the ground for good (a hop in a gust at lift-off is not a failure)
            if math.isnan(self._ground_since):
                self._ground_since = t
            if t - self._ground_since > 1.0:
                self.failed = True
        if self.phase in ("ramp", "roll"):
            self.brake = 0.0
            self.throttle = self.max_throttle * clip((t - self.t_start) / self.ramp, 0.0, 1.0)
            if t - self.t_start >= self.ramp:
                self.phase = "roll"
            self.pitch_to(0.0, s.theta, s.q)  # keep the nose wheel on the runway
            self._steer(s)
            if self.phase == "roll" and s.va >= self.v_rot:
                self.phase = "climbout"
                self.t_clamp_off_s = t
                self._vz_i = self.climb_pitch
            return
        if self.phase == "climbout":
            self.throttle = self.max_throttle
            theta_ref = min(self.climb_pitch, self.pitch_ceiling(s))
            self.pitch_to(theta_ref, s.theta, s.q)
            if s.on_ground:
                self._steer(s)
            else:
                self.steer = 0.0
                self.roll_to(self.bank_for_course(self.heading, s.vn, s.ve), s.phi, s.p, s.r)
            if s.h_m - self._h_ground > self.clearance:
                self.phase = "flying"
                self._speed_i = self.throttle  # hand over to TECS without a throttle step
                self._vz_i = s.theta
            return
        vd_ref = clip(-0.3 * (self.clearance + 5.0 - (s.h_m - self._h_ground)), -3.0, 3.0)
        theta_ref = self.tecs(vd_ref, self.cruise, s, self.max_throttle)
        self.pitch_to(theta_ref, s.theta, s.q)
        self.roll_to(self.bank_for_course(self.heading, s.vn, s.ve), s.phi, s.p, s.r)


class ParkedPilot(Pilot):
    """Parked and armed: motor off, surfaces neutral, brakes set on wheels."""

    def __init__(self, gains: Gains, dt_s: float, *, wheels: bool) -> None:
        super().__init__(gains, dt_s)
        self.wheels = wheels
        self.phase = "parked"

    def update(self, s: State) -> None:
        self.ground(self.wheels)
