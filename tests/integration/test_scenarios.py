"""Scenario draws: seeded, in the SPEC 7 / 12.4 ranges, overrides validated (no JSBSim)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from fwland.core.errors import FwlandError
from fwland.core.trace import RunKey
from fwland.sim.airframes import AIRFRAMES, get_airframe
from fwland.sim.draws import DRAW_TYPES, HandLaunchDraw, ScenarioDraw, draw_columns
from fwland.sim.scenarios import (
    SCENARIO_NAMES,
    SURFACES,
    THROW_ACCEL_RANGE_M_S2,
    draw_scenario,
    nominal_draw,
)


def _pairs() -> list[tuple[str, str]]:
    return [(a, s) for a, af in sorted(AIRFRAMES.items()) for s in af.scenarios]


@pytest.mark.parametrize(("airframe", "scenario"), _pairs())
def test_draws_are_seeded_and_keyed_by_draw_index(airframe: str, scenario: str) -> None:
    a = draw_scenario(airframe, scenario, 7, 3)
    assert a == draw_scenario(airframe, scenario, 7, 3)
    assert a.values != draw_scenario(airframe, scenario, 7, 4).values
    assert a.values != draw_scenario(airframe, scenario, 8, 3).values
    assert a.key == RunKey(airframe, scenario, 7, 3)
    assert isinstance(a.values, DRAW_TYPES[scenario])
    assert tuple(a.flat()) == draw_columns(scenario)  # column names without drawing


def test_scenario_names_match_the_contract() -> None:
    assert SCENARIO_NAMES == ("approach", "hand_launch", "loiter", "ground_wind")


@pytest.mark.parametrize("airframe", sorted(AIRFRAMES))
def test_friction_follows_the_landing_type(airframe: str) -> None:
    af = get_airframe(airframe)
    for k in range(40):
        s = draw_scenario(airframe, "approach", 1, k).values.surface
        static, (lo, hi), rolling = SURFACES[s.surface]
        assert lo <= s.mu_sliding <= hi
        assert s.mu_static == static
        assert (af.landing == "wheels") == (rolling is not None)
        assert (af.landing == "wheels") == math.isfinite(s.mu_rolling)


def test_hand_launch_ranges_spec_7() -> None:
    for k in range(60):
        v = draw_scenario("zagi", "hand_launch", 2, k).values
        assert isinstance(v, HandLaunchDraw)
        assert 0.1 <= v.throw_duration_s <= 0.3
        assert 5.0 <= v.release_pitch_deg <= 15.0
        assert THROW_ACCEL_RANGE_M_S2[0] <= v.throw_accel_m_s2 <= THROW_ACCEL_RANGE_M_S2[1]
        assert 0.8 <= v.release_speed_factor <= 1.4
        assert v.handling_mode in ("standing", "carrying", "tilting", "run_up")
        assert isinstance(v.launch_detection_on, bool)


def test_loiter_records_the_airspeed_sensor_flag() -> None:
    flags = {
        draw_scenario("skywalker_x8", "loiter", 0, k).flat()["airspeed_sensor_failed"]
        for k in range(30)
    }
    assert flags == {True, False}


def test_overrides_replace_values_and_recompute_the_throw() -> None:
    af = get_airframe("skywalker_x8")
    d = nominal_draw("skywalker_x8", "hand_launch", release_speed_factor=0.7).flat()
    assert d["throw_accel_m_s2"] == pytest.approx(0.7 * af.stall_speed_m_s / 0.3)
    d2 = nominal_draw("skywalker_x8", "hand_launch", throw_accel_m_s2=12.5).flat()
    assert d2["throw_accel_m_s2"] == 12.5
    assert nominal_draw("zagi", "approach").values.wind.wind_speed_m_s == 0.0


def test_draw_values_are_read_only() -> None:
    d = draw_scenario("zagi", "approach", 0, 0)
    assert isinstance(d, ScenarioDraw)
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.values.wind.wind_speed_m_s = 3.0  # type: ignore[misc]
    with pytest.raises(TypeError, match="approach draw needs ApproachDraw"):
        ScenarioDraw(d.key, draw_scenario("zagi", "loiter", 0, 0).values)


def test_bad_inputs_are_clear_errors() -> None:
    with pytest.raises(FwlandError, match=r"unknown airframe 'x9'.*aerosonde, skywalker_x8, zagi"):
        draw_scenario("x9", "approach", 0, 0)
    with pytest.raises(FwlandError, match=r"unknown scenario 'landing'.*approach, hand_launch"):
        draw_scenario("zagi", "landing", 0, 0)
    with pytest.raises(FwlandError, match="'aerosonde' does not fly scenario 'hand_launch'"):
        draw_scenario("aerosonde", "hand_launch", 0, 0)
    with pytest.raises(FwlandError, match="unknown override 'wind_m_s'"):
        draw_scenario("zagi", "approach", 0, 0, overrides={"wind_m_s": 1.0})
    with pytest.raises(FwlandError, match="draw index must be >= 0"):
        draw_scenario("zagi", "approach", 0, -1)
