"""A small autopilot that flies the scenario families (SPEC 7) in :mod:`fwland.sim.simulator`.

Pure Python floats (no jsbsim, no numpy in the loop: it runs once per control step and must
cost a few microseconds). :mod:`fwland.sim.simulator` calls :meth:`Pilot.update` with the true state
(SI, NED, radians) and writes the commands it leaves in its attributes to JSBSim.

Loops (classic small-UAV structure, Beard & McLain ch. 6):

- inner: pitch -> elevator (PD + trim integrator), roll -> aileron (PD), yaw damper (rudder);
- outer: airspeed -> throttle (PI), height/sink -> pitch (TECS-lite: vertical speed
  tracking plus a height term), course and cross-track -> bank.
- approach: glide path into the wind, exponential flare on the lowest contact point's height
  down to the drawn touchdown sink rate, throttle cut, wings level, then on the ground
  throttle 0, surfaces neutral (nose-down elevator and brakes for wheels) to rest.
- hand launch: a hand (LOCAL-frame force = weight plus a PD on a hand trajectory:
  standing sway, carrying, raise-and-swing "tilting", run-up), a BODY-frame throw for the
  drawn stroke, release by zeroing both, full-throttle climb at a safe pitch with a
  low-airspeed pitch-down, then level flight at cruise speed.
- loiter: slow flight, headwind or descent at the drawn airspeed; ground_wind: parked.

The hand also holds the attitude through the models' BODY-frame ``hold-moment`` (a PD on roll,
pitch and yaw); "tilting" rolls and pitches the airframe in the hand, raises it overhead and
swings it sideways, and every handling mode returns to the release attitude 1 s before the throw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

G_M_S2 = 9.80665
DEG = math.pi / 180.0
#: The flare starts at the airframe's flare height or this many seconds of sink above the
#: ground, whichever is higher (a slow-pitching airframe needs the time).
FLARE_TIME_S = 2.0
#: Low-pass time constant of the airspeed derivative in TECS (turbulence makes it noisy).
VA_DOT_TAU_S = 1.0


@dataclass(frozen=True)
class Gains:
    """Per-airframe loop gains and trim guesses (normalised surface commands -1..1)."""

    kp_pitch: float = 2.0  # elevator per rad of pitch error (sign handled in code)
    kd_pitch: float = 0.3  # per rad/s of q
    ki_pitch: float = 1.0  # trim integrator per rad*s
    kp_roll: float = 1.2
    kd_roll: float = 0.15
    kp_speed: float = 0.15  # throttle per m/s
    ki_speed: float = 0.1
    k_vz: float = 0.06  # rad pitch per m/s of vertical-speed error
    k_h: float = 0.04  # m/s vertical speed per m height error
    ki_vz: float = 0.02  # rad per (m/s * s)
    k_course: float = 1.0  # rad bank per rad course error
    k_track: float = 0.02  # rad course per m cross-track
    max_bank_rad: float = 20.0 * DEG
    climb_pitch_rad: float = 12.0 * DEG
    trim_pitch_rad: float = 2.0 * DEG
    trim_elevator: float = 0.0
    trim_throttle: float = 0.3
    # Linear aero facts (SPEC 12, as in the models) for trim guesses: C_L0, C_La, C_m0, C_ma,
    # C_mde (per rad) and the elevator travel (rad per unit command).
    cl0: float = 0.0867
    cla: float = 4.020
    clde: float = 0.2781
    cm0: float = 0.02275
    cma: float = -0.4629
    cmde: float = -0.2292
    de_max_rad: float = 30.0 * DEG
    k_yaw_damper: float = 0.2
    kp_flare: float = 0.3  # rad pitch per m/s sink error in the flare
    ground_elevator: float = 0.0  # elevator on the ground (+ = nose down)
    alpha_max_rad: float = 11.0 * DEG  # flare alpha limit (a margin below the stall)


GAINS: dict[str, Gains] = {
    "skywalker_x8": Gains(alpha_max_rad=12.0 * DEG),
    "zagi": Gains(
        kp_pitch=4.0,
        ki_pitch=3.0,
        kd_pitch=0.5,
        alpha_max_rad=10.5 * DEG,
        cl0=0.09167,
        cla=3.5016,
        clde=0.2724,
        cm0=0.02,  # the model's reflex value (aircraft/zagi header), not the published -0.023
        cma=-0.5675,
        cmde=-0.3254,
    ),
    "aerosonde": Gains(
        kp_pitch=3.0,
        kd_pitch=0.3,
        ki_pitch=2.0,
        kp_speed=0.06,
        ki_speed=0.04,
        ground_elevator=0.3,
        alpha_max_rad=10.0 * DEG,
        cl0=0.23,
        cla=5.61,
        clde=0.13,
        cm0=0.0135,
        cma=-2.74,
        cmde=-0.99,
    ),
}


def trim_guess(g: Gains, mass_kg: float, va_m_s: float, area_m2: float) -> tuple[float, float]:
    """Level-flight alpha (rad) and elevator command at ``va_m_s`` from the linear aero facts."""
    q_s = 0.5 * 1.225 * va_m_s * va_m_s * area_m2
    cl = mass_kg * G_M_S2 / q_s
    # C_L0 + C_La a + C_Lde de = C_L and C_m0 + C_ma a + C_mde de = 0, solved for (a, de)
    det = g.cla * g.cmde - g.clde * g.cma
    alpha = ((cl - g.cl0) * g.cmde + g.clde * g.cm0) / det
    alpha = _clip(alpha, -2.0 * DEG, g.alpha_max_rad)
    de = -(g.cm0 + g.cma * alpha) / g.cmde
    return alpha, _clip(de / g.de_max_rad, -0.9, 0.9)


def _clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Pilot:
    """Base pilot: inner loops and command outputs. Subclasses implement :meth:`update`.

    Outputs (read by the simulator after each update): ``throttle`` 0..1, ``elevator``,
    ``aileron``, ``rudder`` -1..1 (+elevator = nose down), ``brake`` 0..1, ``hold_n``
    (NED force vector of the hand, N), ``hold_moment_nm`` (body torque of the hand, N m),
    ``throw_n`` (BODY x force, N), ``held`` (bool).
    """

    def __init__(self, gains: Gains, dt_s: float) -> None:
        self.g = gains
        self.dt = dt_s
        self.throttle = 0.0
        self.elevator = gains.trim_elevator
        self.aileron = 0.0
        self.rudder = 0.0
        self.brake = 0.0
        self.hold_n = (0.0, 0.0, 0.0)
        self.hold_moment_nm = (0.0, 0.0, 0.0)
        self.throw_n = 0.0
        self.held = False
        self.phase = "start"
        self.va_min_m_s = 0.0  # speed protection threshold (set by the simulator)
        self._va_prev = math.nan
        self._va_dot = 0.0
        self._alpha_f = 0.0
        self._pitch_i = gains.trim_elevator
        self._speed_i = gains.trim_throttle
        self._vz_i = gains.trim_pitch_rad

    def set_trim(
        self, pitch_rad: float, elevator: float, throttle: float, alpha_rad: float = 0.0
    ) -> None:
        """Start the integrators at a trim guess (avoids the initial transient)."""
        self._vz_i = pitch_rad
        self._alpha_f = alpha_rad
        self._pitch_i = self.elevator = elevator
        self._speed_i = self.throttle = throttle

    def pitch_to(self, theta_ref: float, theta: float, q: float) -> None:
        """Elevator for a pitch reference (trailing edge down = nose down = +)."""
        g = self.g
        err = theta_ref - theta
        self._pitch_i = _clip(self._pitch_i - g.ki_pitch * err * self.dt, -0.95, 0.95)
        self.elevator = _clip(self._pitch_i - g.kp_pitch * err + g.kd_pitch * q, -1.0, 1.0)

    def roll_to(self, phi_ref: float, phi: float, p: float, r: float) -> None:
        """Aileron for a bank reference, plus a yaw damper on the rudder."""
        g = self.g
        self.aileron = _clip(g.kp_roll * (phi_ref - phi) - g.kd_roll * p, -1.0, 1.0)
        self.rudder = _clip(g.k_yaw_damper * r, -1.0, 1.0)

    def speed_to(self, va_ref: float, va: float, thr_max: float = 1.0) -> None:
        """Throttle PI on true airspeed."""
        g = self.g
        err = va_ref - va
        self._speed_i = _clip(self._speed_i + g.ki_speed * err * self.dt, 0.0, thr_max)
        self.throttle = _clip(self._speed_i + g.kp_speed * err, 0.0, thr_max)

    def climb_to(
        self, vd_ref: float, vd: float, lo: float, hi: float, va: float = math.inf
    ) -> float:
        """Pitch reference that tracks a down velocity (TECS-lite vertical channel).

        Below ``va_min_m_s`` the pitch is lowered (speed has priority over height: no stall).
        """
        g = self.g
        err = vd - vd_ref  # sinking faster than wanted -> pitch up
        slow = self.va_min_m_s - va
        if slow > 0.0:
            err = min(err, 0.0) - 0.5 * slow
        self._vz_i = _clip(self._vz_i + g.ki_vz * err * self.dt, lo, hi)
        return _clip(self._vz_i + g.k_vz * err, lo, hi)

    def tecs(self, vd_ref: float, va_ref: float, s: State, thr_max: float = 1.0) -> float:
        """Total-energy control: throttle on the energy rate, pitch on the energy balance.

        Sets ``throttle`` and returns the pitch reference (rad). Below ``va_min_m_s`` the
        balance is all speed (pitch down before the wing stalls), Lambregts-style.
        """
        g = self.g
        dva = (s.va - self._va_prev) / self.dt if self._va_prev == self._va_prev else 0.0
        self._va_prev = s.va
        self._va_dot += (dva - self._va_dot) * min(self.dt / VA_DOT_TAU_S, 1.0)
        e_h = s.vd - vd_ref  # climb-rate error (m/s, + = climb more)
        va_dot_ref = _clip(0.5 * (va_ref - s.va), -1.5, 1.5)
        e_v = max(s.va, 3.0) / G_M_S2 * (va_dot_ref - self._va_dot)
        w_h = 1.0 if s.va > self.va_min_m_s else 0.0
        ste = e_h + e_v
        seb = w_h * e_h - e_v
        self._speed_i = _clip(self._speed_i + g.ki_speed * ste * self.dt, 0.0, thr_max)
        self.throttle = _clip(self._speed_i + g.kp_speed * ste, 0.0, thr_max)
        k = 1.0 / max(s.va, 3.0)
        self._vz_i = _clip(self._vz_i + g.ki_vz * seb * k * self.dt * 10.0, -0.3, 0.3)
        theta_ref = _clip(self._vz_i + g.k_vz * 10.0 * seb * k, -15.0 * DEG, 15.0 * DEG)
        return min(theta_ref, self.pitch_ceiling(s))

    def pitch_ceiling(self, s: State) -> float:
        """Alpha protection: the pitch at which the (0.5 s low-passed) alpha hits the limit."""
        self._alpha_f += (s.alpha - self._alpha_f) * min(self.dt / 0.5, 1.0)
        return s.theta + self.g.alpha_max_rad - self._alpha_f

    def bank_for_course(self, chi_ref: float, vn: float, ve: float) -> float:
        """Bank reference for a ground course (rad), limited to ``max_bank_rad``."""
        chi = math.atan2(ve, vn)
        b = self.g.max_bank_rad
        return _clip(self.g.k_course * _wrap(chi_ref - chi), -b, b)

    def ground(self, wheels: bool) -> None:
        """On the ground: motor off, wings level surfaces neutral, brakes for wheels."""
        self.throttle = 0.0
        self.elevator = self.g.ground_elevator
        self.aileron = 0.0
        self.rudder = 0.0
        self.brake = 1.0 if wheels else 0.0

    def update(self, s: State) -> None:  # pragma: no cover - abstract
        raise NotImplementedError


class State:
    """The true state handed to :meth:`Pilot.update` (SI, NED, rad); reused every step."""

    __slots__ = (
        "alpha",
        "east_m",
        "h_lc_m",
        "h_m",
        "north_m",
        "on_ground",
        "p",
        "phi",
        "psi",
        "q",
        "r",
        "t_s",
        "theta",
        "va",
        "vd",
        "ve",
        "vn",
    )

    def __init__(self) -> None:
        self.t_s = self.north_m = self.east_m = self.h_m = self.h_lc_m = 0.0
        self.va = self.vn = self.ve = self.vd = 0.0
        self.phi = self.theta = self.psi = self.p = self.q = self.r = 0.0
        self.alpha = 0.0
        self.on_ground = False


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
        chi_ref = self.course - _clip(self.g.k_track * cross, -0.5, 0.5)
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
            frac = _clip(s.h_lc_m / self._h_flare0, 0.0, 1.0)
            vd_ref = self.td_sink + (self._vd_flare0 - self.td_sink) * frac
            err = s.vd - vd_ref
            self._vz_i = _clip(
                self._vz_i + self.g.kp_flare * err * self.dt * 4.0, self.pitch_lo, self.pitch_hi
            )
            theta_ref = _clip(self._vz_i + self.g.kp_flare * err, self.pitch_lo, self.pitch_hi)
            # alpha protection: never pitch the wing into the stall to arrest the sink
            theta_ref = min(theta_ref, self.pitch_ceiling(s))
            self.throttle = self._thr_flare0 * frac * frac  # fade out by touchdown
            phi_ref = 0.0
        self.pitch_to(theta_ref, s.theta, s.q)
        self.roll_to(phi_ref, s.phi, s.p, s.r)


@dataclass(frozen=True)
class Throw:
    """Hand-launch plan (SI; times from the trace start)."""

    mass_kg: float
    heading_rad: float
    t_throw_s: float
    throw_duration_s: float
    throw_accel_m_s2: float
    t_motor_s: float
    handling_mode: str
    intensity: float
    runup_speed_m_s: float
    release_pitch_rad: float
    stall_speed_m_s: float
    cruise_speed_m_s: float
    safe_height_m: float
    max_throttle: float
    inertia_kg_m2: tuple[float, float, float]  # Jx, Jy, Jz (for the hand's torque)
    wing_area_m2: float = 0.0  # for the elevator trim guess at release (0: no guess)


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
        self.failed = False
        self.t_throw_flown_s = math.nan  # the control steps at which the forces switched
        self.t_release_flown_s = math.nan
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
        fade = _clip((p.t_throw_s - 1.0 - t) / 1.0, 0.0, 1.0) if tilt else 0.0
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
            jz * (kp * _wrap(p.heading_rad - s.psi) - kd * s.r),
        )

    def update(self, s: State) -> None:
        p = self.plan
        t = s.t_s
        self.throttle = p.max_throttle if t >= p.t_motor_s else 0.0
        if t < p.t_throw_s:
            self._hand(s)
            self._wrist(s, True)
            return
        if t < p.t_throw_s + p.throw_duration_s:
            if self.phase != "throw":
                self.t_throw_flown_s = t
            self.phase = "throw"
            self.hold_n = (0.0, 0.0, -p.mass_kg * G_M_S2)
            self.throw_n = p.mass_kg * p.throw_accel_m_s2
            self._wrist(s, False)
            return
        if not self.released:
            self.released = True
            self.t_release_flown_s = t
            if p.wing_area_m2 > 0.0:  # start the elevator at trim for the release airspeed
                va = max(s.va, p.stall_speed_m_s)
                self._pitch_i = trim_guess(self.g, p.mass_kg, va, p.wing_area_m2)[1]
            self.held = False
            self.hold_n = (0.0, 0.0, 0.0)
            self.hold_moment_nm = (0.0, 0.0, 0.0)
            self.throw_n = 0.0
            self.phase = "climb"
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
            theta_ref = _clip(theta_ref, -15.0 * DEG, self.g.climb_pitch_rad)
            self._vz_i = s.theta
            if s.h_m > p.safe_height_m:
                self.phase = "cruise"
        else:
            vd_ref = _clip(-0.3 * (p.safe_height_m + 5.0 - s.h_m), -3.0, 3.0)
            theta_ref = self.tecs(vd_ref, p.cruise_speed_m_s, s, p.max_throttle)
        phi_ref = self.bank_for_course(p.heading_rad, s.vn, s.ve) if s.h_m > 5.0 else 0.0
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
        vd_ref = _clip(vd_ff - 0.3 * (h_ref - s.h_m), -3.0, 5.0)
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
