"""Scenario families and how their Monte Carlo draws are drawn (SPEC 7, SPEC 12.4).

:func:`draw_scenario` gives the :class:`~fwland.sim.draws.ScenarioDraw` of one run: its run key
and the family's typed values (:mod:`fwland.sim.draws`: one frozen dataclass per family, unit in
every name). Values come from ``fwland.core.seeding.rng(seed, airframe, scenario, draw_index,
"draw")``, so a sweep can enumerate draws in any order on any worker and get the same flights.

Families (SPEC 7):

- ``approach``: glide path into the wind (with a crosswind offset), flare, touchdown, belly
  slide or rollout with brakes to rest, then armed on the ground. Draws wind, gusts,
  turbulence, approach speed, touchdown sink rate and the surface friction (SPEC 12.4 by the
  airframe's landing type).
- ``hand_launch``: held (standing, carrying, tilting, run-up), a body-axis throw of
  10-40 m/s^2 for 0.1-0.3 s, release at +5..+15 deg pitch, full-throttle climb, level flight.
  The target release airspeed (0.8-1.4 x stall) sets the throw strength, clipped to the SPEC
  range; ``overrides`` may set ``throw_accel_m_s2`` directly (then it is used as given).
- ``loiter``: slow flight near stall, a strong headwind at low groundspeed, or a descent; the
  flag ``airspeed_sensor_failed`` is for the sensor stage (the flight itself does not use it).
- ``ground_wind``: parked and armed on the ground, gusty wind from ahead into the pitot.

Assumptions (ours): wind below 0.6 x stall for flights (a pilot would not fly in more),
0.3-0.7 x stall for parked runs; gusts are 1-cosine gusts of up to 0.5 x the mean wind;
turbulence on or off (JSBSim's Milspec model, which below 1000 ft only switches on/off).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np

from fwland.core import seeding
from fwland.core.errors import FwlandError
from fwland.core.trace import RunKey
from fwland.sim.airframes import Airframe, get_airframe
from fwland.sim.draws import (
    ApproachDraw,
    FamilyDraw,
    GroundWindDraw,
    HandLaunchDraw,
    LoiterDraw,
    ScenarioDraw,
    Surface,
    Value,
    Wind,
    replace_values,
)

SCENARIO_NAMES: tuple[str, ...] = ("approach", "hand_launch", "loiter", "ground_wind")

HANDLING_MODES: tuple[str, ...] = ("standing", "carrying", "tilting", "run_up")
LOITER_KINDS: tuple[str, ...] = ("slow_flight", "headwind", "descent")

#: SPEC 7 hand-launch ranges.
THROW_ACCEL_RANGE_M_S2 = (10.0, 40.0)
THROW_DURATION_RANGE_S = (0.1, 0.3)
RELEASE_PITCH_RANGE_DEG = (5.0, 15.0)
RELEASE_SPEED_FACTOR_RANGE = (0.8, 1.4)

#: SPEC 12.4 friction by surface: (static mu, sliding mu range, rolling mu range or None).
SURFACES: dict[str, tuple[float, tuple[float, float], tuple[float, float] | None]] = {
    "dry_grass": (0.5, (0.25, 0.5), None),
    "wet_grass": (0.35, (0.15, 0.3), None),
    "asphalt": (0.8, (0.5, 0.6), (0.03, 0.05)),
    "short_grass": (0.5, (0.3, 0.4), (0.08, 0.15)),
}
SURFACES_BY_LANDING: dict[str, tuple[str, ...]] = {
    "belly": ("dry_grass", "wet_grass"),
    "wheels": ("asphalt", "short_grass"),
}


def check_scenario(airframe: Airframe, scenario: str) -> None:
    """Raise :class:`FwlandError` if ``scenario`` is unknown or not flown by ``airframe``."""
    if scenario not in SCENARIO_NAMES:
        raise FwlandError(
            f"unknown scenario {scenario!r}; valid scenarios: {', '.join(SCENARIO_NAMES)}"
        )
    if scenario not in airframe.scenarios:
        raise FwlandError(
            f"airframe {airframe.name!r} does not fly scenario {scenario!r}; it supports "
            f"{', '.join(airframe.scenarios)} (see `fwland airframes`)"
        )


def _u(g: np.random.Generator, lo: float, hi: float) -> float:
    return float(g.uniform(lo, hi))


def _wind(g: np.random.Generator, max_m_s: float) -> Wind:
    speed = _u(g, 0.0, max_m_s)
    return Wind(
        wind_speed_m_s=speed,
        wind_from_deg=_u(g, 0.0, 360.0),
        gust_amplitude_m_s=_u(g, 0.0, 0.5) * speed,
        gust_period_s=_u(g, 2.0, 8.0),
        turbulence_on=bool(g.random() < 0.5),
    )


def _surface(g: np.random.Generator, af: Airframe) -> Surface:
    names = SURFACES_BY_LANDING[af.landing]
    name = names[int(g.integers(len(names)))]
    static, sliding, rolling = SURFACES[name]
    mu_sliding = _u(g, *sliding)
    mu_rolling = _u(g, *rolling) if rolling is not None else math.nan
    return Surface(surface=name, mu_static=static, mu_sliding=mu_sliding, mu_rolling=mu_rolling)


def _approach(g: np.random.Generator, af: Airframe) -> ApproachDraw:
    wind = _wind(g, 0.6 * af.stall_speed_m_s)
    return ApproachDraw(
        wind=wind,
        crosswind_angle_deg=_u(g, -30.0, 30.0),
        approach_speed_m_s=af.approach_speed_m_s * _u(g, 0.95, 1.15),
        touchdown_sink_m_s=_u(g, 0.2, 1.0),
        start_height_m=_u(g, 20.0, 35.0),
        ground_time_s=_u(g, 8.0, 15.0),
        surface=_surface(g, af),
    )


def _hand_launch(g: np.random.Generator, af: Airframe) -> HandLaunchDraw:
    wind = _wind(g, 0.5 * af.stall_speed_m_s)
    return HandLaunchDraw(
        wind=wind,
        handling_mode=HANDLING_MODES[int(g.integers(len(HANDLING_MODES)))],
        handling_intensity=_u(g, 0.0, 1.0),
        hold_duration_s=_u(g, 3.0, 10.0),
        throw_duration_s=_u(g, *THROW_DURATION_RANGE_S),
        release_pitch_deg=_u(g, *RELEASE_PITCH_RANGE_DEG),
        release_speed_factor=_u(g, *RELEASE_SPEED_FACTOR_RANGE),
        launch_detection_on=bool(g.random() < 0.5),
        motor_delay_s=_u(g, 0.0, 0.3),
        flight_time_s=_u(g, 20.0, 25.0),
        surface=_surface(g, af),
        throw_accel_m_s2=math.nan,  # follows from the target release speed (draw_scenario)
    )


def _loiter(g: np.random.Generator, af: Airframe) -> LoiterDraw:
    kind = LOITER_KINDS[int(g.integers(len(LOITER_KINDS)))]
    wind = _wind(g, 0.4 * af.stall_speed_m_s)
    airspeed = af.stall_speed_m_s * _u(g, 1.15, 1.4)
    if kind == "headwind":
        speed = airspeed * _u(g, 0.6, 0.9)
        wind = dataclasses.replace(wind, wind_speed_m_s=speed, gust_amplitude_m_s=_u(g, 0.0, 2.0))
    return LoiterDraw(
        wind=wind,
        loiter_kind=kind,
        course_rel_wind_deg=0.0 if kind == "headwind" else _u(g, -180.0, 180.0),
        loiter_airspeed_m_s=airspeed,
        start_height_m=_u(g, 50.0, 80.0),
        descent_rate_m_s=_u(g, 1.0, 4.0) if kind == "descent" else 0.0,
        duration_s=_u(g, 30.0, 45.0),
        airspeed_sensor_failed=bool(g.random() < 0.3),
        surface=_surface(g, af),
    )


def _ground_wind(g: np.random.Generator, af: Airframe) -> GroundWindDraw:
    # Mean 0.3-0.7 x stall with gusts of up to 0.3 x the mean: strong enough to read on the
    # pitot, below what lifts a parked airframe off (a flying wing would fly away at ~stall).
    speed = _u(g, 0.3, 0.7) * af.stall_speed_m_s
    wind = Wind(
        wind_speed_m_s=speed,
        wind_from_deg=_u(g, 0.0, 360.0),
        gust_amplitude_m_s=_u(g, 0.1, 0.3) * speed,
        gust_period_s=_u(g, 2.0, 6.0),
        turbulence_on=True,
    )
    return GroundWindDraw(
        wind=wind,
        crosswind_angle_deg=_u(g, -30.0, 30.0),
        duration_s=_u(g, 40.0, 60.0),
        surface=_surface(g, af),
    )


_FAMILIES = {
    "approach": _approach,
    "hand_launch": _hand_launch,
    "loiter": _loiter,
    "ground_wind": _ground_wind,
}


def _needed_speed_m_s(af: Airframe, v: HandLaunchDraw) -> float:
    """Release airspeed the throw itself must add: the target (``release_speed_factor`` x
    stall) minus the run-up speed and the headwind along the throw."""
    target = v.release_speed_factor * af.stall_speed_m_s
    return max(target - runup_speed_m_s(v) - v.wind.wind_speed_m_s, 0.0)


def throw_accel_for(af: Airframe, v: HandLaunchDraw, *, clip: bool) -> float:
    """Body-axis throw acceleration (m/s^2) that reaches the target release airspeed in the
    stroke; clipped to SPEC 7's 10-40 m/s^2 when ``clip``."""
    accel = _needed_speed_m_s(af, v) / v.throw_duration_s
    return float(np.clip(accel, *THROW_ACCEL_RANGE_M_S2)) if clip else accel


def stroke_duration_for(af: Airframe, v: HandLaunchDraw) -> float:
    """The drawn stroke time (s), lengthened when 40 m/s^2 cannot reach the target in it.

    A thrower who needs more speed pushes longer, not harder than an arm can: the stroke grows
    up to SPEC 7's 0.3 s so that ``accel * duration`` reaches the target release airspeed; a
    target beyond 40 m/s^2 x 0.3 s (plus run-up and headwind) stays a weak throw.
    """
    accel_max, duration_max = THROW_ACCEL_RANGE_M_S2[1], THROW_DURATION_RANGE_S[1]
    needed = _needed_speed_m_s(af, v) / accel_max
    return float(min(max(v.throw_duration_s, needed), duration_max))


def runup_speed_m_s(v: HandLaunchDraw) -> float:
    """Ground speed of the thrower at the throw (m/s): 1-4 m/s for a run-up, else 0."""
    if v.handling_mode != "run_up":
        return 0.0
    return 1.0 + 3.0 * v.handling_intensity


def draw_scenario(
    airframe: str,
    scenario: str,
    seed: int,
    draw_index: int,
    overrides: Mapping[str, Value] | None = None,
) -> ScenarioDraw:
    """Draw the values of one run (see the module docstring); ``overrides`` replace drawn values.

    Unknown airframe or scenario: :class:`FwlandError` listing the valid ones. Override keys
    must be drawn value names (a typo is an error, not a silent no-op).
    """
    af = get_airframe(airframe)
    check_scenario(af, scenario)
    if draw_index < 0:
        raise FwlandError(f"draw index must be >= 0, got {draw_index}")
    g = seeding.rng(seed, airframe, scenario, draw_index, "draw")
    over = dict(overrides or {})
    values: FamilyDraw = replace_values(_FAMILIES[scenario](g, af), over, f"scenario {scenario!r}")
    if isinstance(values, HandLaunchDraw) and "throw_accel_m_s2" not in over:
        clip = "release_speed_factor" not in over
        if clip and "throw_duration_s" not in over:
            values = dataclasses.replace(values, throw_duration_s=stroke_duration_for(af, values))
        values = dataclasses.replace(
            values, throw_accel_m_s2=throw_accel_for(af, values, clip=clip)
        )
    return ScenarioDraw(RunKey(airframe, scenario, seed, draw_index), values)


def nominal_draw(airframe: str, scenario: str, **overrides: Value) -> ScenarioDraw:
    """A calm, textbook draw (no wind, no turbulence, mid-range values) for tests and demos."""
    af = get_airframe(airframe)
    calm: dict[str, Value] = {"wind_speed_m_s": 0.0, "gust_amplitude_m_s": 0.0}
    if scenario != "ground_wind":
        calm["turbulence_on"] = False
    if scenario == "approach":
        calm.update(
            approach_speed_m_s=af.approach_speed_m_s,
            touchdown_sink_m_s=0.5,
            crosswind_angle_deg=0.0,
            start_height_m=25.0,
        )
    elif scenario == "hand_launch":
        calm.update(
            handling_mode="standing",
            handling_intensity=0.3,
            hold_duration_s=3.0,
            throw_duration_s=0.3,
            release_pitch_deg=10.0,
            release_speed_factor=af.hand_launch_speed_m_s / af.stall_speed_m_s,
            launch_detection_on=True,  # PX4's textbook hand launch (auto takeoff)
            motor_delay_s=0.0,
        )
    elif scenario == "ground_wind":
        calm = {}
    calm.update(overrides)
    return draw_scenario(airframe, scenario, 0, 0, overrides=calm)
