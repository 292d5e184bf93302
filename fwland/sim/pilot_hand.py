"""The hand-launch pilot (docs/scenarios.md): held in a hand, thrown along the body, released,
then a full-throttle climb and level flight. The hand is a LOCAL-frame force (weight plus a PD on
a hand trajectory: standing sway, carrying, raise-and-swing "tilting", run-up) and a BODY-frame
torque holding the attitude; the throw a BODY-frame half-sine force ``m A sin(pi s)`` over the
stroke (``s`` from 0 to 1), updated every recorded sample. The hand carries the whole weight up
to the stroke's peak and lets it go with the falling half (``sin(pi s)``), so that it is free
at release. The motor: with launch detection on it starts when the vehicle's launch detector
(:class:`fwland.sim.launch.VehicleLaunch`) says FLYING; otherwise at ``t_motor_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fwland.sim.airframes import Airframe
from fwland.sim.pilot import DEG, G_M_S2, Gains, Pilot, State, clip, trim_guess, wrap


@dataclass(frozen=True)
class Throw:
    """Hand-launch plan (SI; times from the trace start)."""

    mass_kg: float
    heading_rad: float
    t_throw_s: float
    throw_duration_s: float
    throw_peak_m_s2: float
    t_motor_s: float  # when the motor runs up (inf: when the launch detector says so)
    handling_mode: str
    intensity: float
    runup_speed_m_s: float
    release_pitch_rad: float
    stall_speed_m_s: float
    cruise_speed_m_s: float
    safe_height_m: float
    max_throttle: float
    inertia_kg_m2: tuple[float, float, float]  # Jx, Jy, Jz (for the hand's torque)
    airframe: Airframe | None = None  # for the elevator trim guess at release (None: no guess)


class HandLaunchPilot(Pilot):
    """Held in a hand, thrown along the body, then full-throttle climb and level flight."""

    #: Hand PD (per s^2, per s): about 2 Hz, damping 0.9, stiff enough to carry the airframe.
    KP_HAND = (2.0 * math.pi * 2.0) ** 2
    KD_HAND = 2.0 * 0.9 * 2.0 * math.pi * 2.0
    #: Wrist PD on attitude (per s^2, per s): about 3 Hz, damping 0.9.
    KP_WRIST = (2.0 * math.pi * 3.0) ** 2
    KD_WRIST = 2.0 * 0.9 * 2.0 * math.pi * 3.0

    def __init__(self, gains: Gains, dt_s: float, plan: Throw, h0_m: float) -> None:
        super().__init__(gains, dt_s)
        self.plan = plan
        self.h0 = h0_m
        self.phase = "held"
        self.held = True
        self.released = False
        self._release_pending = False
        self.failed = False
        self.t_throw_flown_s = math.nan  # the samples at which the forces switched
        self.t_release_flown_s = math.nan
        self.t_motor_s = plan.t_motor_s  # set by the loop when the launch detector fires
        self._walk_v = 0.0
        self._walk_x = 0.0
        self._cos_h, self._sin_h = math.cos(plan.heading_rad), math.sin(plan.heading_rad)

    def _walk_accel(self, t: float) -> float:
        """Forward acceleration of the thrower (m/s^2) along the heading."""
        p = self.plan
        if p.handling_mode == "carrying":
            u = 0.8 + 0.7 * p.intensity
            if 0.5 <= t < 1.5:
                return u
            if p.t_throw_s - 2.0 <= t < p.t_throw_s - 1.0 and self._walk_v > 0.0:
                return -u
        elif p.handling_mode == "run_up":
            t_ru = 1.5
            if p.t_throw_s - t_ru <= t < p.t_throw_s:
                return p.runup_speed_m_s / t_ru
        return 0.0

    def _wobble(self, t: float) -> tuple[float, float, float, float, float, float, float]:
        """Hand sway: (along, lateral, down) offsets (m), their rates and the down accel."""
        p = self.plan
        env = 0.5 * (1.0 - math.cos(math.pi * min(t, 1.0)))  # fade in: start at rest
        amp = (0.02 + 0.06 * p.intensity) * env
        w1, w2, w3 = 2.0 * math.pi * 0.4, 2.0 * math.pi * 0.55, 2.0 * math.pi * 1.8
        if p.handling_mode == "tilting":  # raise overhead and swing sideways
            T = max(p.t_throw_s - 1.0, 1.0)
            rise = 0.2 + 0.5 * p.intensity
            s = min(t / T, 1.0)
            d = -rise * 0.5 * (1.0 - math.cos(math.pi * s))
            vd = -rise * 0.5 * math.pi / T * math.sin(math.pi * s) if t < T else 0.0
            ad = -rise * 0.5 * (math.pi / T) ** 2 * math.cos(math.pi * s) if t < T else 0.0
            lat = 3.0 * amp * math.sin(w1 * t)
            return 0.0, lat, d, 0.0, 3.0 * amp * w1 * math.cos(w1 * t), vd, ad
        bob = amp * 0.5 if p.handling_mode in ("carrying", "run_up") else amp * 0.1
        along = amp * math.sin(w1 * t)
        lat = amp * math.sin(w2 * t)
        d = bob * math.sin(w3 * t)
        return (
            along,
            lat,
            d,
            amp * w1 * math.cos(w1 * t),
            amp * w2 * math.cos(w2 * t),
            bob * w3 * math.cos(w3 * t),
            -bob * w3 * w3 * math.sin(w3 * t),
        )

    def _hand(self, s: State) -> None:
        """Hand force (NED, N) tracking the hand trajectory, weight included."""
        t = s.t_s
        a_walk = self._walk_accel(t)
        self._walk_v = max(self._walk_v + a_walk * self.dt, 0.0)
        self._walk_x += self._walk_v * self.dt
        al, la, d, val, vla, vd, ad = self._wobble(t)
        c, sn = self._cos_h, self._sin_h
        x = self._walk_x + al
        vx = self._walk_v + val
        pn, pe = x * c - la * sn, x * sn + la * c
        vn, ve = vx * c - vla * sn, vx * sn + vla * c
        kp, kd, m = self.KP_HAND, self.KD_HAND, self.plan.mass_kg
        fn = m * (a_walk * c + kp * (pn - s.north_m) + kd * (vn - s.vn))
        fe = m * (a_walk * sn + kp * (pe - s.east_m) + kd * (ve - s.ve))
        fd = m * (ad + kp * ((-self.h0 + d) - (-s.h_m)) + kd * (vd - s.vd) - G_M_S2)
        self.hold_n = (fn, fe, fd)

    def _wrist(self, s: State, tilt: bool) -> None:
        """Hand torque (body, N m) holding the attitude reference (tilting while ``tilt``)."""
        p = self.plan
        t = s.t_s
        fade = clip((p.t_throw_s - 1.0 - t) / 1.0, 0.0, 1.0) if tilt else 0.0
        wob = 2.0 * DEG * p.intensity * math.sin(2.0 * math.pi * 0.7 * t)
        roll_ref = wob
        pitch_ref = p.release_pitch_rad
        if p.handling_mode == "tilting" and fade > 0.0:
            roll_ref += 25.0 * DEG * p.intensity * math.sin(2.0 * math.pi * 0.3 * t) * fade
            pitch_ref += 10.0 * DEG * p.intensity * math.sin(2.0 * math.pi * 0.2 * t) * fade
        kp, kd = self.KP_WRIST, self.KD_WRIST
        jx, jy, jz = p.inertia_kg_m2
        self.hold_moment_nm = (
            jx * (kp * (roll_ref - s.phi) - kd * s.p),
            jy * (kp * (pitch_ref - s.theta) - kd * s.q),
            jz * (kp * wrap(p.heading_rad - s.psi) - kd * s.r),
        )

    def launch_detected(self, t_s: float) -> None:
        """The vehicle's launch detector reached FLYING at ``t_s``: the motor runs up."""
        if not t_s >= self.t_motor_s:
            self.t_motor_s = t_s

    def hand_sample(self, t: float) -> None:
        """Per recorded sample while held: the stroke's force, and the release at its end."""
        p = self.plan
        if t < p.t_throw_s:
            return
        if t < p.t_throw_s + p.throw_duration_s:
            if self.phase != "throw":
                self.t_throw_flown_s = t
                self.phase = "throw"
            s = (t - p.t_throw_s) / p.throw_duration_s
            shape = math.sin(math.pi * s)
            support = 1.0 if s < 0.5 else shape
            self.hold_n = (0.0, 0.0, -p.mass_kg * G_M_S2 * support)
            self.throw_n = p.mass_kg * p.throw_peak_m_s2 * shape
            return
        if not self.released:
            self._release(t)

    def _release(self, t: float) -> None:
        p = self.plan
        self.released = True
        self.t_release_flown_s = t
        self.held = False
        self.hold_n = (0.0, 0.0, 0.0)
        self.hold_moment_nm = (0.0, 0.0, 0.0)
        self.throw_n = 0.0
        self.phase = "climb"
        self._release_pending = p.airframe is not None

    def update(self, s: State) -> None:
        p = self.plan
        t = s.t_s
        self.throttle = p.max_throttle if t >= self.t_motor_s else 0.0
        if t < p.t_throw_s:
            self._hand(s)
            self._wrist(s, True)
            return
        if not self.released:
            self.hand_sample(t)
            if not self.released:
                self._wrist(s, False)
                return
        if self._release_pending:
            # start the elevator at trim for the release airspeed
            self._release_pending = False
            af = p.airframe
            assert af is not None
            va = max(s.va, p.stall_speed_m_s)
            self._pitch_i = trim_guess(af, self.g, p.mass_kg, va, af.wing_area_m2)[1]
        self._fly(s)

    def _fly(self, s: State) -> None:
        p = self.plan
        if s.on_ground or self.phase == "ground":
            self.phase = "ground"
            self.failed = True
            self.ground(False)
            return
        va_min = 1.25 * p.stall_speed_m_s
        if self.phase == "climb":
            theta_ref = self.g.climb_pitch_rad - 0.05 * max(va_min - s.va, 0.0)
            theta_ref = clip(theta_ref, -15.0 * DEG, self.g.climb_pitch_rad)
            self._vz_i = s.theta
            if s.h_m > p.safe_height_m:
                self.phase = "cruise"
        else:
            vd_ref = clip(-0.3 * (p.safe_height_m + 5.0 - s.h_m), -3.0, 3.0)
            theta_ref = self.tecs(vd_ref, p.cruise_speed_m_s, s, p.max_throttle)
        phi_ref = self.bank_for_course(p.heading_rad, s.vn, s.ve) if s.h_m > 5.0 else 0.0
        self.pitch_to(theta_ref, s.theta, s.q)
        self.roll_to(phi_ref, s.phi, s.p, s.r)
