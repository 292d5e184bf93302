"""How to fly one draw: the initial state, the pilot and when the run ends, per scenario family.

:func:`plan_flight` turns a :class:`~fwland.sim.draws.ScenarioDraw` into a :class:`Plan` for
:mod:`fwland.sim.loop`, reading the airframe's facts from :mod:`fwland.sim.airframes` and its
mass properties from the JSBSim session. The hand launch's motor start comes from the
detector's launch logic (:func:`motor_start_s`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fwland.core.params import make_params
from fwland.detector import launch
from fwland.sim.draws import (
    ApproachDraw,
    GroundWindDraw,
    HandLaunchDraw,
    LoiterDraw,
    ScenarioDraw,
    Wind,
)
from fwland.sim.pilot import GAINS, Pilot, trim_guess
from fwland.sim.pilot_hand import HandLaunchPilot, Throw
from fwland.sim.pilot_modes import ApproachPilot, LoiterPilot, ParkedPilot
from fwland.sim.scenarios import runup_speed_m_s
from fwland.sim.session import SLUG_KG, SLUGFT2_KGM2, InitialState, Session


@dataclass
class Plan:
    """How to fly one draw: initial state, pilot, and when to stop (s)."""

    init: InitialState
    pilot: Pilot
    t_max_s: float  # hard end of the run
    after_stop_s: float  # the run ends this long after the vehicle stopped (inf: never early)
    preroll_s: float = 0.0  # settle on the ground before t = 0 (not recorded)
    t_throw_s: float = math.nan
    t_release_s: float = math.nan
    t_motor_s: float = math.nan  # hand launch: when the motor runs up (inf: never)


def _course_rad(wind: Wind, offset_deg: float) -> float:
    return math.radians(wind.wind_from_deg + offset_deg)


def _ground_init(sess: Session, yaw: float) -> InitialState:
    lowest = max(z for _x, _y, z in sess.contact_offsets_m())  # FRD: z down
    return InitialState(0.0, 0.0, lowest + 0.005, (0.0, 0.0, 0.0), 0.0, 0.0, yaw)


def _air_init(
    sess: Session,
    pilot: Pilot,
    pos: tuple[float, float, float],
    course: float,
    va: float,
    gamma: float,
    wind: np.ndarray,
) -> InitialState:
    """Wings level on ``course`` at airspeed ``va``, flight path ``gamma`` (air-relative), in
    trim as far as the linear aero facts tell (the pilot's integrators start there too)."""
    af = sess.af
    alpha, de = trim_guess(af, pilot.g, af.mass_kg, va, af.wing_area_m2)
    pilot.set_trim(alpha + gamma, de, pilot.g.trim_throttle, alpha)
    v_air = (va * math.cos(gamma) * math.cos(course), va * math.cos(gamma) * math.sin(course))
    v = (v_air[0] + wind[0], v_air[1] + wind[1], -va * math.sin(gamma))
    return InitialState(pos[0], pos[1], pos[2], v, 0.0, alpha + gamma, course)


def _plan_approach(sess: Session, v: ApproachDraw, dt: float, wind0: np.ndarray) -> Plan:
    af = sess.af
    gs_rad = math.radians(af.glide_slope_deg)
    course = _course_rad(v.wind, v.crosswind_angle_deg)
    h0 = v.start_height_m
    along = -h0 / math.tan(gs_rad)
    va = v.approach_speed_m_s
    pilot = ApproachPilot(
        GAINS[af.name],
        dt,
        course_rad=course,
        glide_slope_rad=gs_rad,
        approach_speed_m_s=va,
        flare_height_m=af.flare_height_m,
        touchdown_sink_m_s=v.touchdown_sink_m_s,
        pitch_limits_rad=(
            math.radians(af.min_touchdown_pitch_deg + 1.0),
            math.radians(af.max_touchdown_pitch_deg - 2.0),
        ),
        wheels=bool(af.wheel_names),
    )
    pos = (along * math.cos(course), along * math.sin(course), h0)
    init = _air_init(sess, pilot, pos, course, va, -gs_rad, wind0)
    t_flight = -along / max(va - v.wind.wind_speed_m_s, 3.0)
    return Plan(init, pilot, t_flight + 60.0, v.ground_time_s)


def motor_start_s(v: HandLaunchDraw) -> float:
    """When the motor runs up in a hand launch (s; inf = never).

    With launch detection on, PX4 idles the motor until its launch detector fires: the throw
    must exceed FW_LAUN_AC_THLD for FW_LAUN_AC_T (:func:`fwland.detector.launch.push_detected_s`
    with the default profile's PX4 defaults), then the motor waits FW_LAUN_MOT_DEL (the drawn
    ``motor_delay_s``). A weaker throw is never detected and the airframe glides (a real
    failed-launch mode). With detection off the pilot runs the motor up 1 s before the throw.
    The simulated autopilot uses PX4's defaults, not the swept parameters.
    """
    t_throw = v.hold_duration_s
    if not v.launch_detection_on:
        return t_throw - 1.0
    params = make_params(overrides={"FW_LAUN_DETCN_ON": 1.0, "FW_LAUN_MOT_DEL": v.motor_delay_s})
    detected = launch.push_detected_s(v.throw_accel_m_s2, v.throw_duration_s, params)
    return t_throw + detected + params["FW_LAUN_MOT_DEL"]


def _plan_hand_launch(sess: Session, v: HandLaunchDraw, dt: float, wind0: np.ndarray) -> Plan:
    af = sess.af
    heading = math.radians(v.wind.wind_from_deg)
    t_throw = v.hold_duration_s
    t_release = t_throw + v.throw_duration_s
    t_motor = motor_start_s(v)
    jx, jy, jz = (sess.get(f"inertia/i{a}{a}-slugs_ft2") * SLUGFT2_KGM2 for a in "xyz")
    plan = Throw(
        mass_kg=sess.get("inertia/mass-slugs") * SLUG_KG,
        heading_rad=heading,
        t_throw_s=t_throw,
        throw_duration_s=v.throw_duration_s,
        throw_accel_m_s2=v.throw_accel_m_s2,
        t_motor_s=t_motor,
        handling_mode=v.handling_mode,
        intensity=v.handling_intensity,
        runup_speed_m_s=runup_speed_m_s(v),
        release_pitch_rad=math.radians(v.release_pitch_deg),
        stall_speed_m_s=af.stall_speed_m_s,
        cruise_speed_m_s=af.cruise_speed_m_s,
        safe_height_m=25.0,
        max_throttle=af.max_throttle,
        inertia_kg_m2=(jx, jy, jz),
        airframe=af,
    )
    h0 = 1.5
    pilot = HandLaunchPilot(GAINS[af.name], dt, plan, h0)
    init = InitialState(0.0, 0.0, h0, (0.0, 0.0, 0.0), 0.0, plan.release_pitch_rad, heading)
    t_max = t_release + v.flight_time_s
    return Plan(
        init, pilot, t_max, 5.0, t_throw_s=t_throw, t_release_s=t_release, t_motor_s=t_motor
    )


def _plan_loiter(sess: Session, v: LoiterDraw, dt: float, wind0: np.ndarray) -> Plan:
    af = sess.af
    course = _course_rad(v.wind, v.course_rel_wind_deg)
    va = v.loiter_airspeed_m_s
    h0 = v.start_height_m
    pilot = LoiterPilot(
        GAINS[af.name],
        dt,
        course_rad=course,
        airspeed_m_s=va,
        start_height_m=h0,
        descent_rate_m_s=v.descent_rate_m_s,
    )
    gamma = -math.asin(min(v.descent_rate_m_s / va, 0.3))
    init = _air_init(sess, pilot, (0.0, 0.0, h0), course, va, gamma, wind0)
    return Plan(init, pilot, v.duration_s, math.inf)


def _plan_ground_wind(sess: Session, v: GroundWindDraw, dt: float, wind0: np.ndarray) -> Plan:
    af = sess.af
    pilot = ParkedPilot(GAINS[af.name], dt, wheels=bool(af.wheel_names))
    init = _ground_init(sess, _course_rad(v.wind, v.crosswind_angle_deg))
    return Plan(init, pilot, v.duration_s, math.inf, preroll_s=3.0)


def plan_flight(sess: Session, draw: ScenarioDraw, dt_s: float, wind0: np.ndarray) -> Plan:
    """The :class:`Plan` of ``draw``; the pilot steps every ``dt_s``; ``wind0`` the mean wind."""
    v = draw.values
    if isinstance(v, ApproachDraw):
        return _plan_approach(sess, v, dt_s, wind0)
    if isinstance(v, HandLaunchDraw):
        return _plan_hand_launch(sess, v, dt_s, wind0)
    if isinstance(v, LoiterDraw):
        return _plan_loiter(sess, v, dt_s, wind0)
    return _plan_ground_wind(sess, v, dt_s, wind0)
