"""The pilots of the approach, loiter and ground-wind families (SPEC 7); the hand launch is in
:mod:`fwland.sim.pilot_hand`. Each sets its commands from the true state once per control step.
"""

from __future__ import annotations

import math

from fwland.sim.pilot import FLARE_TIME_S, Gains, Pilot, State, clip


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
    """Straight flight on ``course_rad`` at ``airspeed_m_s``, level or descending."""

    def __init__(
        self,
        gains: Gains,
        dt_s: float,
        *,
        course_rad: float,
        airspeed_m_s: float,
        start_height_m: float,
        descent_rate_m_s: float,
        floor_m: float = 15.0,
    ) -> None:
        super().__init__(gains, dt_s)
        self.course = course_rad
        self.va_ref = airspeed_m_s
        self.h0 = start_height_m
        self.rate = descent_rate_m_s
        self.floor = floor_m
        self.phase = "loiter"

    def update(self, s: State) -> None:
        h_ref = max(self.h0 - self.rate * s.t_s, self.floor)
        vd_ff = self.rate if h_ref > self.floor else 0.0
        vd_ref = clip(vd_ff - 0.3 * (h_ref - s.h_m), -3.0, 5.0)
        theta_ref = self.tecs(vd_ref, self.va_ref, s)
        self.pitch_to(theta_ref, s.theta, s.q)
        self.roll_to(self.bank_for_course(self.course, s.vn, s.ve), s.phi, s.p, s.r)


class ParkedPilot(Pilot):
    """Parked and armed: motor off, surfaces neutral, brakes set on wheels."""

    def __init__(self, gains: Gains, dt_s: float, *, wheels: bool) -> None:
        super().__init__(gains, dt_s)
        self.wheels = wheels
        self.phase = "parked"

    def update(self, s: State) -> None:
        self.ground(self.wheels)
