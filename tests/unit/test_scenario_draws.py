"""Hand-launch draws reach their target release speed whenever SPEC 7's envelope allows."""

import numpy as np

from fwland.sim.airframes import get_airframe
from fwland.sim.draws import HandLaunchDraw
from fwland.sim.scenarios import (
    THROW_ACCEL_RANGE_M_S2,
    THROW_DURATION_RANGE_S,
    draw_scenario,
    runup_speed_m_s,
)


def test_throws_stay_in_the_spec_envelope_and_reach_the_target_when_they_can() -> None:
    for airframe in ("skywalker_x8", "zagi"):
        stall = get_airframe(airframe).stall_speed_m_s
        for i in range(200):
            v = draw_scenario(airframe, "hand_launch", 0, i).values
            assert isinstance(v, HandLaunchDraw)
            accel, duration = v.throw_accel_m_s2, v.throw_duration_s
            assert THROW_ACCEL_RANGE_M_S2[0] <= accel <= THROW_ACCEL_RANGE_M_S2[1]
            assert THROW_DURATION_RANGE_S[0] <= duration <= THROW_DURATION_RANGE_S[1]
            needed = v.release_speed_factor * stall
            needed -= runup_speed_m_s(v) + v.wind.wind_speed_m_s
            reachable = THROW_ACCEL_RANGE_M_S2[1] * THROW_DURATION_RANGE_S[1]
            if needed <= reachable:
                # the stroke delivers the speed (or more, when 10 m/s^2 is already too much)
                assert accel * duration >= needed - 1e-9
            else:
                assert accel == THROW_ACCEL_RANGE_M_S2[1]
                assert duration == THROW_DURATION_RANGE_S[1]


def test_a_short_stroke_is_lengthened_not_silently_weakened() -> None:
    over = {"throw_duration_s": 0.1, "wind_speed_m_s": 0.0, "handling_mode": "standing"}
    # the override pins the duration: it is used as given (tests may want a weak throw) ...
    pinned = draw_scenario("zagi", "hand_launch", 0, 0, overrides=over).flat()
    assert pinned["throw_duration_s"] == 0.1
    # ... while a drawn short stroke grows until 40 m/s^2 reaches the target
    lengthened = [
        draw_scenario("zagi", "hand_launch", 0, i).flat()["throw_duration_s"] for i in range(100)
    ]
    assert np.min(lengthened) >= THROW_DURATION_RANGE_S[0]
    assert np.mean(np.asarray(lengthened) > 0.25) > 0.3
