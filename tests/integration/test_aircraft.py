"""Plausibility of the three JSBSim airframes (issue 3, docs/airframes.md): flight, stall, thrust,
ground.

Each check runs the real model in a fresh FGFDMExec at the airframe's recommended step
(:attr:`fwland.sim.airframes.Airframe.physics_dt_s`). Definitions used here:

- Level flight "held": a pitch/throttle hold written below (pitch from altitude and climb rate,
  throttle from airspeed, wings level on aileron) keeps altitude within 2 m and true airspeed
  within 1 m/s of cruise over 20 s after a 30 s settle.
- Stall: from cruise, throttle 0, the same hold keeps commanding altitude (pitch command allowed
  up to 45 deg, which saturates the elevator), so the airframe decelerates at about 1 g of lift.
  The stall speed is the true airspeed when the static lift coefficient ``aero/fwland/CL-static``
  peaks (C_L max), searched until the angle of attack first exceeds the model's blend angle a0
  by 3 deg (or 60 s). It must be within 15 % of the stall speed stated in docs/airframes.md.
- Static thrust: on the ground, held by friction 5 and brakes, full throttle, after 3 s.
- Rest: after 3 s on the ground at zero throttle, the IMU-like specific force
  ``accelerations/a-pilot-z`` is -9.81 m/s^2 within 0.1 and the contact loads sum to the weight.
- Belly slide: started on the ground at speed V with throttle 0, sliding mu written into every
  contact, stop distance within 25 % of V^2 / (2 mu g) (docs/airframes.md). Aerosonde: braked
  rollout against main-wheel braking with load transfer.
- Inertia sign (docs/airframes.md): a pure body roll moment from the ``hold-moment`` external
  reaction at zero airspeed gives r_dot / p_dot = Jxz / Jz (positive for all three).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from fwland.sim.airframe_checks import rest_on_ground
from fwland.sim.airframes import (
    AIRFRAMES,
    N_PER_LBF,
    Airframe,
    aircraft_dir,
    contact_property,
    get_airframe,
)

jsbsim = pytest.importorskip("jsbsim")

pytestmark = pytest.mark.jsbsim

FT_M = 0.3048
G_M_S2 = 9.80665
NAMES = tuple(AIRFRAMES)

#: Stall angle a0 (rad) stated in each model file (docs/airframes.md).
STALL_ALPHA_RAD = {"skywalker_x8": 0.267, "zagi": 0.2618, "aerosonde": 0.2443}
#: (Jxz, Jz) kg m^2 from docs/airframes.md.
JXZ_JZ = {"skywalker_x8": (0.031, 0.400), "zagi": (0.0015, 0.1712), "aerosonde": (0.1204, 1.759)}
#: docs/airframes.md static thrust bands (N).
THRUST_BAND_N = {"skywalker_x8": (20.0, 25.0), "zagi": (7.0, 9.0), "aerosonde": (78.0, 92.0)}


def new_fdm(af: Airframe, dt_s: float | None = None) -> Any:
    """A fresh, silent FGFDMExec with the airframe's model loaded."""
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(str(aircraft_dir()))
    assert fdm.load_model(af.model_name), af.model_name
    fdm.set_dt(af.physics_dt_s if dt_s is None else dt_s)
    return fdm


def contact_prefix(af: Airframe, i: int) -> str:
    """JSBSim 1.3.3 puts BOGEY contacts under gear/unit[i], STRUCTURE under contact/unit[i]."""
    return contact_property(af, i, "").rstrip("/")


def start_air(fdm: Any, v_m_s: float, h_m: float = 100.0) -> None:
    fdm["ic/h-agl-ft"] = h_m / FT_M
    fdm["ic/vt-fps"] = v_m_s / FT_M
    fdm["ic/gamma-deg"] = 0.0
    fdm.run_ic()


@dataclass
class Hold:
    """Pitch/throttle/wings-level hold. Elevator +1 = nose down, aileron +1 = roll right."""

    v_ref_m_s: float
    h_ref_m: float
    throttle: float | None = None  # fixed throttle, or None for the airspeed loop
    theta_max_rad: float = math.radians(30.0)
    theta0_rad: float = 0.03
    thr_int: float = 0.5
    h_int: float = 0.0

    def step(self, fdm: Any, dt_s: float) -> None:
        h = fdm["position/h-agl-ft"] * FT_M
        hdot = -fdm["velocities/v-down-fps"] * FT_M
        v = fdm["velocities/vt-fps"] * FT_M
        theta = fdm["attitude/theta-rad"]
        self.h_int = min(max(self.h_int + (self.h_ref_m - h) * dt_s, -30.0), 30.0)
        theta_cmd = self.theta0_rad + 0.05 * (self.h_ref_m - h) - 0.08 * hdot + 0.02 * self.h_int
        theta_cmd = min(max(theta_cmd, -0.3), self.theta_max_rad)
        elev = 2.0 * (theta - theta_cmd) + 0.4 * fdm["velocities/q-rad_sec"]
        fdm["fcs/elevator-cmd-norm"] = min(max(elev, -1.0), 1.0)
        phi = fdm["attitude/phi-rad"]
        ail = -1.5 * phi - 0.3 * fdm["velocities/p-rad_sec"]
        fdm["fcs/aileron-cmd-norm"] = min(max(ail, -1.0), 1.0)
        if self.throttle is None:
            self.thr_int = min(max(self.thr_int + 0.05 * (self.v_ref_m_s - v) * dt_s, 0.0), 1.0)
            thr = self.thr_int + 0.1 * (self.v_ref_m_s - v)
        else:
            thr = self.throttle
        fdm["fcs/throttle-cmd-norm"] = min(max(thr, 0.0), 1.0)


def run_hold(fdm: Any, hold: Hold, seconds: float) -> Iterator[float]:
    """Step the hold for ``seconds``, yielding the simulation time after each step."""
    dt = fdm.get_delta_t()
    for _ in range(round(seconds / dt)):
        hold.step(fdm, dt)
        fdm.run()
        yield fdm.get_sim_time()


@dataclass(frozen=True)
class Cruise:
    dh_max_m: float
    dv_max_m_s: float
    throttle: float
    alpha_deg: float


def fly_cruise(af: Airframe) -> Cruise:
    """Settle 30 s at cruise with the hold, then record 20 s of deviations and trim values."""
    fdm = new_fdm(af)
    start_air(fdm, af.cruise_speed_m_s)
    hold = Hold(af.cruise_speed_m_s, 100.0)
    for _ in run_hold(fdm, hold, 30.0):
        pass
    dh = dv = 0.0
    thr: list[float] = []
    alpha: list[float] = []
    for _ in run_hold(fdm, hold, 20.0):
        dh = max(dh, abs(fdm["position/h-agl-ft"] * FT_M - 100.0))
        dv = max(dv, abs(fdm["velocities/vt-fps"] * FT_M - af.cruise_speed_m_s))
        thr.append(fdm["fcs/throttle-pos-norm"])
        alpha.append(fdm["aero/alpha-deg"])
    return Cruise(dh, dv, sum(thr) / len(thr), sum(alpha) / len(alpha))


def stall_speed(af: Airframe) -> float:
    """Idle deceleration with altitude hold; true airspeed at C_L max (see module docstring)."""
    fdm = new_fdm(af)
    start_air(fdm, af.cruise_speed_m_s)
    hold = Hold(af.cruise_speed_m_s, 100.0)
    for _ in run_hold(fdm, hold, 5.0):
        pass
    hold.throttle = 0.0
    hold.theta_max_rad = math.radians(45.0)  # saturates the elevator once C_L max is passed
    best_cl, v_at_best = -1.0, math.nan
    for _ in run_hold(fdm, hold, 60.0):
        alpha = fdm["aero/alpha-rad"]
        if alpha > STALL_ALPHA_RAD[af.name] + math.radians(3.0):
            break
        cl = fdm["aero/fwland/CL-static"]
        if cl > best_cl:
            best_cl, v_at_best = cl, fdm["velocities/vt-fps"] * FT_M
    return v_at_best


def static_thrust_n(af: Airframe) -> float:
    fdm = new_fdm(af)
    rest_on_ground(fdm, seconds=1.0)
    set_friction(fdm, af, static_mu=5.0, sliding_mu=5.0)  # the test stand holds it in place
    fdm["fcs/left-brake-cmd-norm"] = fdm["fcs/right-brake-cmd-norm"] = 1.0
    fdm["fcs/throttle-cmd-norm"] = 1.0
    _steps(fdm, 3.0)
    return float(fdm["propulsion/engine/thrust-lbs"]) * N_PER_LBF


def set_friction(fdm: Any, af: Airframe, static_mu: float, sliding_mu: float) -> None:
    """Per-run friction: write both coefficients of every contact (JSBSim 1.3.3 properties)."""
    for i in range(len(af.contact_names)):
        fdm[f"{contact_prefix(af, i)}/static_friction_coeff"] = static_mu
        fdm[f"{contact_prefix(af, i)}/dynamic_friction_coeff"] = sliding_mu


def _steps(fdm: Any, seconds: float) -> None:
    for _ in range(round(seconds / fdm.get_delta_t())):
        fdm.run()


@pytest.mark.parametrize("name", NAMES)
def test_level_flight_at_cruise_is_held(name: str) -> None:
    af = get_airframe(name)
    c = fly_cruise(af)
    assert c.dh_max_m < 2.0
    assert c.dv_max_m_s < 1.0
    assert 0.05 < c.throttle < 0.95
    assert 0.0 < c.alpha_deg < 8.0


@pytest.mark.parametrize("name", NAMES)
def test_idle_slow_down_stalls_near_spec_stall_speed(name: str) -> None:
    af = get_airframe(name)
    v_stall = stall_speed(af)
    assert abs(v_stall / af.spec_stall_speed_m_s - 1.0) < 0.15, v_stall
    assert v_stall == pytest.approx(af.stall_speed_m_s, rel=0.03)  # the registry's value


@pytest.mark.parametrize("name", NAMES)
def test_static_thrust_in_spec_band(name: str) -> None:
    lo, hi = THRUST_BAND_N[name]
    assert lo <= static_thrust_n(get_airframe(name)) <= hi


@pytest.mark.parametrize("name", NAMES)
def test_rests_on_contacts_with_one_g(name: str) -> None:
    af = get_airframe(name)
    fdm = new_fdm(af)
    rest_on_ground(fdm)
    assert fdm["accelerations/a-pilot-z-ft_sec2"] * FT_M == pytest.approx(-G_M_S2, abs=0.1)
    loads = [fdm[f"fwland/load-{c}-n"] for c in af.contact_names]
    assert sum(loads) == pytest.approx(af.weight_n, rel=0.02)
    wows = [fdm[f"{contact_prefix(af, i)}/WOW"] for i in range(len(af.contact_names))]
    assert any(wows)
    assert abs(fdm["attitude/phi-deg"]) < 1.0


@pytest.mark.parametrize("name", NAMES)
def test_pure_roll_moment_couples_into_yaw_with_jxz_over_jz(name: str) -> None:
    af = get_airframe(name)
    fdm = new_fdm(af)
    fdm["ic/h-agl-ft"] = 1000.0
    fdm["ic/vt-fps"] = 0.0
    fdm.run_ic()
    fdm["external_reactions/hold/magnitude"] = af.weight_lbf  # no free fall, no airspeed
    fdm["external_reactions/hold-moment/l"] = 1.0
    fdm["external_reactions/hold-moment/magnitude-lbsft"] = 2.0
    _steps(fdm, 0.05)
    p, r = fdm["velocities/p-rad_sec"], fdm["velocities/r-rad_sec"]
    jxz, jz = JXZ_JZ[name]
    assert p > 0
    assert r / p == pytest.approx(jxz / jz, rel=0.05)


#: (initial ground speed m/s, sliding mu) per airframe; mu differs from the XML default on purpose.
SLIDE_CASES = {"skywalker_x8": (12.0, 0.25), "zagi": (12.0, 0.2), "aerosonde": (10.0, 0.3)}


def slide_distance_m(af: Airframe, v0_m_s: float, mu: float) -> float:
    """Ground distance from sliding (wheels: braked) at ``v0_m_s`` with throttle 0 to a stop."""
    fdm = new_fdm(af)
    rest_on_ground(fdm, seconds=0.5)
    fdm["ic/u-fps"] = v0_m_s / FT_M
    fdm["ic/h-agl-ft"] = fdm["position/h-agl-ft"]
    fdm.run_ic()
    set_friction(fdm, af, static_mu=1.4 * mu, sliding_mu=mu)
    dist, dt = 0.0, fdm.get_delta_t()
    for _ in range(round(20.0 / dt)):
        fdm.run()
        vg = fdm["velocities/vg-fps"] * FT_M
        dist += vg * dt
        if vg < 0.05:
            break
    return dist


@pytest.mark.parametrize("name", ["skywalker_x8", "zagi"])
def test_belly_slide_stops_near_v2_over_2_mu_g(name: str) -> None:
    af = get_airframe(name)
    v0, mu = SLIDE_CASES[name]
    expected = v0**2 / (2 * mu * G_M_S2)
    assert slide_distance_m(af, v0, mu) == pytest.approx(expected, rel=0.25)


def braked_rollout_m(af: Airframe, v0_m_s: float, mu: float) -> float:
    """Aerosonde: full main-wheel brakes from ``v0_m_s``, braking mu written per wheel."""
    fdm = new_fdm(af)
    rest_on_ground(fdm, seconds=0.5)
    fdm["ic/u-fps"] = v0_m_s / FT_M
    fdm["ic/h-agl-ft"] = fdm["position/h-agl-ft"]
    fdm.run_ic()
    set_friction(fdm, af, static_mu=mu, sliding_mu=mu)
    fdm["fcs/left-brake-cmd-norm"] = fdm["fcs/right-brake-cmd-norm"] = 1.0
    dist, dt = 0.0, fdm.get_delta_t()
    for _ in range(round(20.0 / dt)):
        fdm.run()
        vg = fdm["velocities/vg-fps"] * FT_M
        dist += vg * dt
        if vg < 0.05:
            break
    return dist


def test_braked_rollout_matches_main_wheel_braking_with_load_transfer() -> None:
    """Only the mains brake: a/g = mu f_main / (1 + mu h / L) (h CG height, L wheelbase)."""
    af = get_airframe("aerosonde")
    v0, mu = 10.0, 0.5
    f_main, h_m, wheelbase_m = 0.45 / 0.53, 0.28, 0.53  # nose 0.45 m ahead, mains 0.08 m behind
    a_g = mu * f_main / (1.0 + mu * h_m / wheelbase_m)
    expected = v0**2 / (2 * a_g * G_M_S2)
    assert braked_rollout_m(af, v0, mu) == pytest.approx(expected, rel=0.25)


@pytest.mark.parametrize("name", ["skywalker_x8", "zagi"])
def test_hold_force_reads_one_g_and_throw_accelerates_along_the_body(name: str) -> None:
    """docs/airframes.md: LOCAL hold = weight keeps the IMU at 1 g; BODY throw pushes along +x."""
    af = get_airframe(name)
    fdm = new_fdm(af)
    fdm["ic/h-agl-ft"] = 5.0 / FT_M
    fdm["ic/vt-fps"] = 0.0
    fdm["ic/theta-deg"] = 10.0
    fdm.run_ic()
    fdm["external_reactions/hold/magnitude"] = af.weight_lbf
    _steps(fdm, 0.5)
    f_x = fdm["accelerations/a-pilot-x-ft_sec2"] * FT_M
    f_z = fdm["accelerations/a-pilot-z-ft_sec2"] * FT_M
    assert math.hypot(f_x, f_z) == pytest.approx(G_M_S2, rel=0.02)
    assert abs(fdm["velocities/v-down-fps"] * FT_M) < 0.05
    throw_n = 2.0 * af.weight_n  # about 20 m/s^2 along the body
    fdm["external_reactions/throw/magnitude"] = throw_n / N_PER_LBF
    _steps(fdm, 0.2)
    assert fdm["velocities/u-fps"] * FT_M == pytest.approx(0.2 * throw_n / af.mass_kg, rel=0.15)


def test_ground_friction_factor_scales_the_sliding_mu_of_every_contact() -> None:
    """The alternative per-run route: ``ground/static-friction-factor = mu / sliding_mu_model``."""
    af = get_airframe("skywalker_x8")
    v0, mu = 12.0, 0.2
    fdm = new_fdm(af)
    rest_on_ground(fdm, seconds=0.5)
    fdm["ic/u-fps"] = v0 / FT_M
    fdm["ic/h-agl-ft"] = fdm["position/h-agl-ft"]
    fdm.run_ic()
    fdm["ground/static-friction-factor"] = mu / af.sliding_mu_model
    dist, dt = 0.0, fdm.get_delta_t()
    for _ in range(round(20.0 / dt)):
        fdm.run()
        vg = fdm["velocities/vg-fps"] * FT_M
        dist += vg * dt
        if vg < 0.05:
            break
    assert dist == pytest.approx(v0**2 / (2 * mu * G_M_S2), rel=0.1)


def static_cl(af: Airframe, alpha_deg: float) -> float:
    """``aero/fwland/CL-static`` of the model at ``alpha_deg`` (initial condition in the air)."""
    fdm = new_fdm(af)
    fdm["ic/h-agl-ft"] = 300.0
    fdm["ic/vt-fps"] = af.cruise_speed_m_s / FT_M
    fdm["ic/alpha-deg"] = alpha_deg
    fdm.run_ic()
    return float(fdm["aero/fwland/CL-static"])


@pytest.mark.parametrize("name", NAMES)
def test_post_stall_lift_is_a_plateau_not_a_flat_plate(name: str) -> None:
    """Real wings keep most of their lift past the stall (a sin 2a-shaped plateau, Viterna and
    Corrigan 1982); the flat plate the blend used to fall to lost 73 % between 12.7 and 20 deg."""
    af = get_airframe(name)
    cl = {a: static_cl(af, a) for a in (5.0, 12.7, 20.0, 30.0, 40.0)}
    cl_max = max(static_cl(af, a) for a in np.arange(8.0, 18.0, 0.5))
    assert cl[20.0] / cl[12.7] > 0.65
    for a in (20.0, 30.0, 40.0):
        assert 0.6 * cl_max < cl[a] < 0.9 * cl_max, (a, cl[a], cl_max)
    assert cl[5.0] < cl[12.7]  # attached flow below the stall
    # the 1 g stall speed this C_L max predicts is the measured one
    v = math.sqrt(2 * af.weight_n / (1.225 * af.wing_area_m2 * cl_max))
    assert v == pytest.approx(af.stall_speed_m_s, rel=0.04)
