"""The hand-launch throw (docs/scenarios.md): the stroke envelope and the peak a thrower needs
for a target release airspeed. Pure math (no jsbsim).

A half-sine stroke of peak A over T adds ``2 A T / pi`` along the body; the thrower faces into
the wind, so the headwind at the hand's height, the run-up speed and (with the motor running)
about 80 % of the static thrust over the stroke count towards the release airspeed too.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from fwland.sim.airframes import Airframe
from fwland.sim.draws import HandLaunchDraw
from fwland.sim.world import log_law_factor

#: Hand-launch envelope (docs/scenarios.md): a smooth stroke along the body.
THROW_PEAK_RANGE_M_S2 = (25.0, 60.0)
THROW_DURATION_RANGE_S = (0.12, 0.3)
RELEASE_PITCH_RANGE_DEG = (5.0, 15.0)
RELEASE_SPEED_FACTOR_RANGE = (0.8, 1.4)
#: Height of the airframe in the thrower's hand (m).
HAND_HEIGHT_M = 1.5


def release_headwind_m_s(v: HandLaunchDraw) -> float:
    """Mean headwind at the hand's height (the thrower faces into the wind), m/s."""
    return v.wind.wind_u10_m_s * log_law_factor(HAND_HEIGHT_M, v.surface.z0_m)


def _needed_speed_m_s(af: Airframe, v: HandLaunchDraw) -> float:
    """Release airspeed the stroke itself must add: the target (``release_speed_factor`` x
    stall) minus the run-up speed, the headwind and, with the motor running, about 80 % of the
    static thrust over the stroke (the thrust falls with airspeed)."""
    target = v.release_speed_factor * af.stall_speed_m_s
    thrust = 0.8 * af.static_thrust_n / af.mass_kg * v.throw_duration_s
    motor = thrust if v.motor_in_hand_s > 0.0 else 0.0
    return max(target - runup_speed_m_s(v) - release_headwind_m_s(v) - motor, 0.0)


def half_sine_speed_m_s(peak_m_s2: float, duration_s: float) -> float:
    """Speed a half-sine stroke of ``peak_m_s2`` and ``duration_s`` adds: ``2 A T / pi``."""
    return 2.0 * peak_m_s2 * duration_s / math.pi


def throw_peak_for(af: Airframe, v: HandLaunchDraw, *, clip: bool) -> float:
    """Peak of the half-sine stroke (m/s^2) that reaches the target release airspeed; clipped
    to :data:`THROW_PEAK_RANGE_M_S2` when ``clip``."""
    peak = _needed_speed_m_s(af, v) * math.pi / (2.0 * v.throw_duration_s)
    return float(np.clip(peak, *THROW_PEAK_RANGE_M_S2)) if clip else peak


def stroke_duration_for(af: Airframe, v: HandLaunchDraw) -> float:
    """The drawn stroke time (s), lengthened when the strongest peak cannot reach the target.

    A thrower who needs more speed pushes longer, not harder than an arm can: the stroke grows
    up to 0.3 s so that the half-sine reaches the target release airspeed; a target beyond
    60 m/s^2 over 0.3 s (plus run-up, headwind and thrust) stays a weak throw.
    """
    peak_max, duration_max = THROW_PEAK_RANGE_M_S2[1], THROW_DURATION_RANGE_S[1]
    duration = v.throw_duration_s
    for _ in range(3):  # the thrust share grows with the stroke: a few fixed-point steps
        needed = _needed_speed_m_s(af, dataclasses.replace(v, throw_duration_s=duration))
        duration = min(max(v.throw_duration_s, needed * math.pi / (2.0 * peak_max)), duration_max)
    return float(duration)


def runup_speed_m_s(v: HandLaunchDraw) -> float:
    """Ground speed of the thrower at the throw (m/s): 1-4 m/s for a run-up, else 0."""
    if v.handling_mode != "run_up":
        return 0.0
    return 1.0 + 3.0 * v.handling_intensity
