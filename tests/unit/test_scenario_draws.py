"""Hand-launch draws reach their target release speed whenever the throw envelope allows."""

import math

import numpy as np

from fwland.sim.airframes import get_airframe
from fwland.sim.draws import HandLaunchDraw
from fwland.sim.scenarios import draw_scenario
from fwland.sim.throws import (
    THROW_DURATION_RANGE_S,
    THROW_PEAK_RANGE_M_S2,
    half_sine_speed_m_s,
    release_headwind_m_s,
    runup_speed_m_s,
)


def test_throws_stay_in_the_envelope_and_reach_the_target_when_they_can() -> None:
    for airframe in ("skywalker_x8", "zagi"):
        af = get_airframe(airframe)
        for i in range(200):
            v = draw_scenario(airframe, "hand_launch", 0, i).values
            assert isinstance(v, HandLaunchDraw)
            peak, duration = v.throw_peak_m_s2, v.throw_duration_s
            assert THROW_PEAK_RANGE_M_S2[0] <= peak <= THROW_PEAK_RANGE_M_S2[1]
            assert THROW_DURATION_RANGE_S[0] <= duration <= THROW_DURATION_RANGE_S[1]
            needed = v.release_speed_factor * af.stall_speed_m_s
            needed -= runup_speed_m_s(v) + release_headwind_m_s(v)
            if v.motor_in_hand_s > 0:
                needed -= 0.8 * af.static_thrust_n / af.mass_kg * duration
            reachable = half_sine_speed_m_s(THROW_PEAK_RANGE_M_S2[1], THROW_DURATION_RANGE_S[1])
            if needed <= reachable - 0.5:
                # the stroke delivers the speed (or more, when 25 m/s^2 is already too much)
                assert half_sine_speed_m_s(peak, duration) >= needed - 1e-6
            elif needed > reachable + 0.5:
                assert peak == THROW_PEAK_RANGE_M_S2[1]
                assert duration == THROW_DURATION_RANGE_S[1]


def test_a_short_stroke_is_lengthened_not_silently_weakened() -> None:
    over = {"throw_duration_s": 0.12, "wind_u10_m_s": 0.0, "handling_mode": "standing"}
    # the override pins the duration: it is used as given (tests may want a weak throw) ...
    pinned = draw_scenario("zagi", "hand_launch", 0, 0, overrides=over).flat()
    assert pinned["throw_duration_s"] == 0.12
    # ... while a drawn short stroke grows until the strongest peak reaches the target
    lengthened = [
        draw_scenario("zagi", "hand_launch", 0, i).flat()["throw_duration_s"] for i in range(100)
    ]
    assert np.min(lengthened) >= THROW_DURATION_RANGE_S[0]
    assert np.mean(np.asarray(lengthened) > 0.25) > 0.3


def test_every_throw_can_trip_the_launch_detector_unless_it_is_weak() -> None:
    """A half-sine of peak A above 30 m/s^2 stays above it for T (1 - 2 asin(30/A) / pi): every
    stroke of the envelope with a peak of 45 m/s^2 or more is above PX4's threshold for three
    50 Hz samples, so an undetected launch is a weak (gentle or short) throw, not a stroke shape
    that cannot reach the threshold."""
    for i in range(200):
        v = draw_scenario("skywalker_x8", "hand_launch", 1, i).values
        assert isinstance(v, HandLaunchDraw)
        if v.throw_peak_m_s2 >= 45.0:
            above = v.throw_duration_s * (1 - 2 * math.asin(30.0 / v.throw_peak_m_s2) / math.pi)
            assert above > 0.06  # three 50 Hz samples
