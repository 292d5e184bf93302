"""fwland.sim.simulator on the real JSBSim models: approaches, belly slides, throws, truth,
determinism."""

from __future__ import annotations

import hashlib
import math
import multiprocessing as mp
import re
import shutil
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from fwland.core.trace import Trace
from fwland.sim.airframes import AIRCRAFT_DIR_ENV, AIRFRAMES, get_airframe
from fwland.sim.errors import SimulationDiverged, SimulationTimeout
from fwland.sim.record import first_rest_s
from fwland.sim.scenarios import draw_scenario, nominal_draw
from fwland.sim.session import Session
from fwland.sim.simulator import simulate

pytestmark = pytest.mark.jsbsim

HAND = sorted(a for a, af in AIRFRAMES.items() if af.launch == "hand")
BELLY = sorted(a for a, af in AIRFRAMES.items() if af.landing == "belly")
G = 9.81


@cache
def _nominal(airframe: str, scenario: str) -> Trace:
    return simulate(nominal_draw(airframe, scenario))


def _digest(tr: Trace) -> str:
    h = hashlib.sha256()
    for name, col in tr.columns().items():
        h.update(name.encode())
        h.update(np.ascontiguousarray(col).tobytes())
    h.update(repr(sorted(tr.events().items())).encode())
    return h.hexdigest()


def _digest_in_child(args: tuple[str, str, int, int]) -> str:
    return _digest(simulate(draw_scenario(*args)))


@pytest.mark.parametrize("airframe", sorted(AIRFRAMES))
def test_nominal_approach_touches_down_gently_and_comes_to_rest(airframe: str) -> None:
    af = get_airframe(airframe)
    tr = _nominal(airframe, "approach")
    m = tr.meta
    assert math.isfinite(tr.t_touchdown_s) and math.isfinite(tr.t_rest_s)
    assert tr.t_rest_s > tr.t_touchdown_s
    assert 0.0 < m["touchdown_sink_m_s"] < 1.5
    assert af.min_touchdown_pitch_deg <= m["touchdown_pitch_deg"] <= af.max_touchdown_pitch_deg
    assert abs(m["touchdown_roll_deg"]) < 5.0
    after = tr.t_s >= tr.t_rest_s
    assert tr.on_ground[after].all() and not tr.airborne[after].any()
    assert tr.airborne[tr.t_s < tr.t_touchdown_s].all()
    assert tr.armed.all() and not tr.held.any()
    # at rest on the ground the ideal IMU reads 1 g up, once the pitch-over on the gear (rest
    # is translation only) has died out; the body rates are small but not required to be
    f = np.sqrt(tr.f_x_m_s2**2 + tr.f_y_m_s2**2 + tr.f_z_m_s2**2)
    assert np.allclose(f[tr.t_s >= tr.t_rest_s + 2.0], 9.78, atol=0.05)
    assert tr.meta["rocking_p95_rad_s"] < 0.05  # calm air
    assert tr.t_s[-1] >= tr.t_rest_s + 8.0  # armed on the ground to the end


@pytest.mark.parametrize("airframe", BELLY)
def test_belly_slide_matches_v2_over_2_mu_g(airframe: str) -> None:
    tr = _nominal(airframe, "approach")
    mu = float(tr.meta["draw"]["mu_sliding"])
    v = tr.meta["touchdown_groundspeed_m_s"]
    expected = v * v / (2.0 * mu * G)
    assert tr.meta["slide_distance_m"] == pytest.approx(expected, rel=0.25)


@pytest.mark.parametrize("airframe", HAND)
def test_nominal_throw_climbs_above_15_m_within_15_s_without_stalling(airframe: str) -> None:
    af = get_airframe(airframe)
    tr = _nominal(airframe, "hand_launch")
    assert not tr.failed_launch and math.isnan(tr.t_touchdown_s)
    flying = tr.t_s >= tr.t_release_s
    high = np.flatnonzero(tr.height_agl_m > 15.0)
    assert high.size and tr.t_s[high[0]] - tr.t_release_s < 15.0
    assert tr.airspeed_true_m_s[flying].min() > af.stall_speed_m_s
    assert np.degrees(tr.alpha_rad[flying]).max() < 12.0
    assert tr.held[~flying].all() and not tr.held[flying].any()
    stroke = float(tr.meta["draw"]["throw_duration_s"])
    assert tr.t_release_s - tr.t_throw_s == pytest.approx(stroke, abs=0.006)  # per sample
    # the vehicle's launch detector started the motor during the stroke
    assert tr.t_throw_s < tr.meta["launch_detected_s"] == tr.meta["motor_start_s"] < tr.t_release_s


@pytest.mark.parametrize("airframe", HAND)
def test_hand_holds_the_airframe_at_1_g_before_the_throw(airframe: str) -> None:
    tr = _nominal(airframe, "hand_launch")
    before = tr.t_s < tr.t_throw_s
    f = np.sqrt(tr.f_x_m_s2**2 + tr.f_y_m_s2**2 + tr.f_z_m_s2**2)
    assert f[before].mean() == pytest.approx(9.78, abs=0.1)
    assert np.abs(tr.height_agl_m[before] - 1.5).max() < 0.1
    assert not tr.on_ground[before].any() and not tr.airborne[before].any()
    throw = (tr.t_s >= tr.t_throw_s + 0.02) & (tr.t_s < tr.t_release_s)
    assert tr.f_x_m_s2[throw].mean() > 25.0  # the stroke is along the body


@pytest.mark.parametrize("airframe", HAND)
def test_a_throw_too_gentle_for_the_launch_detector_glides_down_as_a_failed_launch(
    airframe: str,
) -> None:
    # a 28 m/s^2 half-sine never exceeds FW_LAUN_AC_THLD = 30: the motor stays off in the air
    # (the impact on the ground may trip the launch detector, as it would on a real vehicle)
    d = nominal_draw(airframe, "hand_launch", throw_peak_m_s2=28.0, launch_detection_on=True)
    tr = simulate(d)
    assert tr.failed_launch
    assert math.isfinite(tr.t_touchdown_s) and tr.t_touchdown_s > tr.t_release_s
    assert not tr.meta["launch_detected_s"] < tr.t_touchdown_s
    assert not np.any(tr.throttle_cmd[tr.t_s <= tr.t_touchdown_s] > 0)
    assert tr.height_agl_m.max() < 3.0
    assert tr.meta["release_airspeed_m_s"] < get_airframe(airframe).stall_speed_m_s


@pytest.mark.parametrize("airframe", sorted(AIRFRAMES))
def test_loiter_and_ground_wind_fly_their_draws(airframe: str) -> None:
    lo = simulate(draw_scenario(airframe, "loiter", 0, 1))
    assert not lo.on_ground.any() and lo.airborne.all()
    assert lo.airspeed_true_m_s[400:].min() > 0.95 * get_airframe(airframe).stall_speed_m_s
    assert lo.height_agl_m.min() > 10.0
    # a windy parked draw of each (the flying wings' pitots sit 0.1 m up, in the log-law's calm)
    windy = {"aerosonde": 1, "skywalker_x8": 6, "zagi": 4}
    gw = simulate(draw_scenario(airframe, "ground_wind", 0, windy[airframe]))
    assert gw.on_ground.mean() > 0.99 and gw.armed.all()
    assert np.hypot(gw.wind_north_m_s, gw.wind_east_m_s).max() > 3.0
    assert gw.airspeed_true_m_s.max() > 3.0  # wind blows into the pitot


def test_same_draw_is_bit_identical_also_in_another_process() -> None:
    args = ("skywalker_x8", "approach", 11, 2)
    here = _digest(simulate(draw_scenario(*args)))
    assert here == _digest(simulate(draw_scenario(*args)))
    with mp.get_context("spawn").Pool(1) as pool:
        assert pool.apply(_digest_in_child, (args,)) == here
    assert _digest(simulate(draw_scenario("skywalker_x8", "approach", 12, 2))) != here


def test_turbulence_is_seeded() -> None:
    d = draw_scenario("zagi", "ground_wind", 3, 0)
    a, b = simulate(d), simulate(d)
    assert np.array_equal(a.wind_north_m_s, b.wind_north_m_s)
    assert np.std(np.diff(a.wind_north_m_s)) > 0.0


def test_timeout_raises() -> None:
    with pytest.raises(SimulationTimeout, match="wall clock"):
        simulate(nominal_draw("zagi", "approach"), timeout_s=0.0)


def test_first_rest_needs_half_a_second() -> None:
    t = np.arange(0, 2.0, 0.01)
    rest = (t > 0.5) & (t < 0.9) | (t > 1.0)
    assert first_rest_s(t, rest) == pytest.approx(1.51)
    assert math.isnan(first_rest_s(t, np.zeros_like(rest)))


def test_a_blown_up_state_raises_simulation_diverged() -> None:
    with pytest.raises(SimulationDiverged, match=r"blew up at t = 0\.000 s"):
        simulate(nominal_draw("zagi", "loiter", start_height_m=6000.0))


@pytest.mark.parametrize("airframe", sorted(AIRFRAMES))
def test_contact_loads_carry_the_weight_at_rest(airframe: str) -> None:
    tr = _nominal(airframe, "approach")
    assert tr.contact_names == get_airframe(airframe).contact_names
    at_rest = tr.t_s >= tr.t_rest_s
    total = tr.contact_load_n[at_rest].sum(axis=1)
    assert total == pytest.approx(get_airframe(airframe).mass_kg * 9.78, rel=0.02)


@pytest.mark.parametrize("airframe", sorted(AIRFRAMES))
def test_kinematic_acceleration_is_the_derivative_of_velocity(airframe: str) -> None:
    tr = _nominal(airframe, "approach")
    # past the first 0.2 s (the start's transient, where the acceleration changes fastest)
    air = np.flatnonzero(tr.airborne)[40:-10]
    for a, v in (
        (tr.a_north_m_s2, tr.v_north_m_s),
        (tr.a_east_m_s2, tr.v_east_m_s),
        (tr.a_down_m_s2, tr.v_down_m_s),
    ):
        assert np.abs(np.gradient(v, tr.t_s)[air] - a[air]).max() < 0.02
        assert np.abs(a[tr.t_s >= tr.t_rest_s + 2.0]).max() < 0.01  # settled on the gear


# --- the physics rate per phase (docs/world.md "Integration") ---------------------------------


def _servo_rate(sess: Session, steps: int) -> float:
    """Measured slew rate (normalised per s) of the first servo after a full-scale command."""
    cmd = "fcs/elevator-cmd-norm"
    pos = sess.getter(next(n for n in SERVO_POSITIONS if sess.pm.hasNode(n)))
    sess.set(cmd, -1.0)
    for _ in range(2000):
        sess.fdm.run()
    sess.set(cmd, 1.0)
    t0, p0 = sess.fdm.get_sim_time(), pos()
    for _ in range(steps):
        sess.fdm.run()
    return (pos() - p0) / (sess.fdm.get_sim_time() - t0)


SERVO_POSITIONS = ("fcs/elevon-left-pos-norm", "fcs/elevator-pos-norm")


@pytest.mark.parametrize("airframe", sorted(AIRFRAMES))
def test_servos_slew_at_their_stated_rate_whatever_the_step(airframe: str) -> None:
    # 200 deg/s over 30 deg of travel = 6.667 per second: at the load step and after a change
    # (JSBSim fixes a component's step at load: before the fix they slewed at 33.3 per second)
    sess = Session(get_airframe(airframe), 1.0 / 600.0, 1)
    sess.set("ic/h-agl-ft", 300.0)
    sess.set("ic/u-fps", 50.0)
    sess.fdm.run_ic()
    assert sess.multirate
    assert _servo_rate(sess, 30) == pytest.approx(6.667, rel=1e-3)
    sess.set_step(1.0 / 200.0)
    assert _servo_rate(sess, 10) == pytest.approx(6.667, rel=1e-3)


def test_free_flight_and_parked_phases_take_fewer_steps() -> None:
    draw = nominal_draw("zagi", "approach")
    fixed = simulate(draw, physics_hz=600.0)
    tr = _nominal("zagi", "approach")
    assert tr.meta["physics_rates_hz"] == {"contact": 600.0, "air": 200.0, "rest": 400.0}
    assert fixed.meta["jsbsim_steps"] == 3 * (fixed.n - 1)  # 600 Hz on every 200 Hz sample
    free = int(np.sum(tr.lowest_contact_agl_m[:-1] > 2.0))
    assert tr.meta["jsbsim_steps"] < fixed.meta["jsbsim_steps"] - 1.9 * free  # 1 step, not 3
    assert abs(tr.t_touchdown_s - fixed.t_touchdown_s) < 0.05


def test_a_model_without_the_step_following_servo_flies_at_one_rate(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # a model as older fwland versions wrote it: constant servo rate limits
    root = tmp_path / "aircraft"
    shutil.copytree(Path(__file__).resolve().parents[2] / "aircraft", root)
    xml = root / "zagi" / "zagi.xml"
    text = xml.read_text()
    text = text.replace(
        "<rate_limit>fwland/fcs/servo-rate-norm_s</rate_limit>", "<rate_limit>6.667</rate_limit>"
    )
    text = re.sub(r"<property value=\"1\">fwland/physics/dt-ratio</property>", "", text)
    text = re.sub(r"<pure_gain name=\"servo rate\">.*?</pure_gain>", "", text, flags=re.S)
    xml.write_text(text)
    monkeypatch.setenv(AIRCRAFT_DIR_ENV, str(root))
    sess = Session(get_airframe("zagi"), 1.0 / 600.0, 1)
    assert not sess.multirate
    tr = simulate(nominal_draw("zagi", "approach"))
    assert tr.meta["jsbsim_steps"] == 3 * (tr.n - 1)
