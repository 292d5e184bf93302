"""The world near the ground in real JSBSim flights: the wind profile at the CG and at the pitot,
the surface-layer turbulence, the runway takeoff, loiter orbits, the throw and the vehicle's own
launch detector."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwland.sensing.config import SensorConfig
from fwland.sensing.cycles import build_detector_inputs
from fwland.sim.airframes import AIRFRAMES, get_airframe
from fwland.sim.draws import HandLaunchDraw
from fwland.sim.scenarios import draw_scenario, nominal_draw
from fwland.sim.simulator import simulate
from fwland.sim.world import friction_velocity_m_s, log_law_factor, log_law_factors

pytestmark = pytest.mark.jsbsim


def _parked(airframe: str, z0: float, turbulence: bool, seconds: float = 40.0) -> np.ndarray:
    d = draw_scenario(
        airframe,
        "ground_wind",
        0,
        1,
        overrides={
            "wind_u10_m_s": 6.0,
            "z0_m": z0,
            "gust_amplitude_m_s": 0.0,
            "turbulence_on": turbulence,
            "crosswind_angle_deg": 0.0,
            "duration_s": seconds,
        },
    )
    tr = simulate(d)
    assert tr.on_ground.all()
    assert tr.meta["pitot_height_parked_m"] == pytest.approx(
        get_airframe(airframe).pitot_height_m, abs=0.01
    )
    return np.asarray(tr.pitot_flow_m_s)


@pytest.mark.parametrize("airframe", sorted(AIRFRAMES))
@pytest.mark.parametrize("z0", [0.01, 0.03])
def test_a_parked_pitot_sees_the_log_law_wind_at_its_height(airframe: str, z0: float) -> None:
    flow = _parked(airframe, z0, turbulence=False)
    expected = log_law_factor(get_airframe(airframe).pitot_height_m, z0)
    assert flow.mean() / 6.0 == pytest.approx(expected, rel=0.03)
    assert flow.mean() / 6.0 < 0.55  # a fraction of the 10 m wind


@pytest.mark.parametrize("airframe", ["skywalker_x8", "aerosonde"])
def test_parked_gusts_have_the_surface_layer_intensity(airframe: str) -> None:
    flow = _parked(airframe, 0.03, turbulence=True, seconds=60.0)
    expected = log_law_factor(get_airframe(airframe).pitot_height_m, 0.03)
    assert flow.mean() / 6.0 == pytest.approx(expected, rel=0.2)
    u_star = friction_velocity_m_s(6.0, 0.03)
    assert np.std(flow) / u_star == pytest.approx(2.5, rel=0.25)  # sigma_u = 2.5 u*


def test_the_mean_wind_follows_the_height_down_to_the_ground() -> None:
    d = nominal_draw("skywalker_x8", "approach", wind_u10_m_s=5.0, z0_m=0.02)
    tr = simulate(d)
    w = np.hypot(tr.wind_north_m_s, tr.wind_east_m_s)
    expected = 5.0 * log_law_factors(tr.height_agl_m, 0.02)
    sel = tr.height_agl_m > 0.05
    # applied every physics step inside JSBSim (read one step later): within 1 %
    assert np.abs(w[sel] - expected[sel]).max() < 0.01 * 5.0 + 1e-6
    assert w[0] > 1.1 * 5.0 and w[-1] < 0.5 * 5.0  # 25 m up vs parked


def test_runway_takeoff_lifts_off_at_a_plausible_speed_and_distance() -> None:
    af = get_airframe("aerosonde")
    for i in range(3):
        d = draw_scenario("aerosonde", "runway_takeoff", 0, i)
        tr = simulate(d)
        m = tr.meta
        assert not tr.failed_launch
        assert 1.05 * af.stall_speed_m_s <= m["liftoff_airspeed_m_s"] <= 1.6 * af.stall_speed_m_s
        assert 15.0 <= m["ground_roll_m"] <= 150.0
        assert tr.t_throw_s < m["runway_clamp_off_s"] <= tr.t_release_s
        clamp = tr.runway_clamp
        assert not clamp[tr.t_s < tr.t_throw_s].any() and not clamp[tr.airborne].any()
        assert tr.height_agl_m.max() > 10.0
        inputs = build_detector_inputs(
            tr, sensor=SensorConfig(), airspeed_path="px4", profile="px4-1.18", seed=0
        )
        assert np.asarray(inputs.runway_clamp).any() and not np.asarray(inputs.launch_waiting).any()


def test_a_loiter_orbit_banks_and_its_groundspeed_swings_with_the_wind() -> None:
    d = nominal_draw(
        "skywalker_x8",
        "loiter",
        loiter_kind="orbit",
        bank_deg=30.0,
        loiter_airspeed_m_s=13.0,
        wind_u10_m_s=3.0,
        duration_s=45.0,
        descent_rate_m_s=0.0,
    )
    tr = simulate(d)
    late = tr.t_s > 5.0
    assert np.degrees(tr.roll_rad[late]).mean() == pytest.approx(30.0, abs=3.0)
    gs = tr.groundspeed_m_s[late]
    wind = 3.0 * log_law_factor(float(np.mean(tr.height_agl_m)), float(d.flat()["z0_m"]))
    assert gs.max() - gs.min() == pytest.approx(2 * wind, rel=0.3)
    assert tr.airspeed_true_m_s[late].min() > get_airframe("skywalker_x8").stall_speed_m_s


def test_the_vehicle_launch_detector_and_the_sensor_stage_agree() -> None:
    n_checked = 0
    for i in range(12):
        d = draw_scenario("skywalker_x8", "hand_launch", 4, i)
        assert isinstance(d.values, HandLaunchDraw)
        if not d.values.launch_detection_on:
            continue
        tr = simulate(d)
        inputs = build_detector_inputs(
            tr, sensor=SensorConfig(), airspeed_path="px4", profile="px4-1.18", seed=4
        )
        waiting = np.asarray(inputs.launch_waiting)
        t_det = tr.meta["launch_detected_s"]
        if math.isnan(t_det):
            assert waiting.all()
        else:
            assert float(inputs.t_s[np.argmax(~waiting)]) == pytest.approx(t_det, abs=1e-9)
            n_checked += 1
    assert n_checked >= 2


def test_throws_release_near_their_target_airspeed() -> None:
    af = get_airframe("skywalker_x8")
    ratios = []
    for i in range(6):
        d = nominal_draw(
            "skywalker_x8",
            "hand_launch",
            release_speed_factor=0.9 + 0.08 * i,
            throw_duration_s=0.3,
            launch_detection_on=bool(i % 2),
            motor_in_hand_s=0.0 if i % 2 else 2.0,
        )
        tr = simulate(d)
        ratios.append(
            tr.meta["release_airspeed_m_s"]
            / (d.flat()["release_speed_factor"] * af.stall_speed_m_s)
        )
        assert not tr.failed_launch
    assert np.mean(ratios) == pytest.approx(1.0, abs=0.1)
