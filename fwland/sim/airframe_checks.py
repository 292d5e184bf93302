"""The checks ``fwland airframe new`` flies on a generated model (docs/airframes.md "The
checks"), in JSBSim through :class:`fwland.sim.session.Session` at the model's step (1/400 s),
sea level, calm air. The definitions follow ``tests/integration/test_aircraft.py`` (which
measures the bundled models the same way):

- **level trim at cruise**: a pitch/throttle hold (pitch from height and climb rate, throttle
  from airspeed, wings level) settles 25 s at the cruise speed, then 10 s are averaged: the
  throttle, angle of attack and elevator; "held" means height within 2 m and airspeed within
  1 m/s;
- **climb**: full throttle, pitch holding 1.3 x the measured stall speed, the mean climb rate
  over the last 10 s of 25 s;
- **stall**: from cruise, throttle 0, the same hold keeps commanding height (pitch up to 45 deg,
  which saturates the elevator), so the airframe slows at about 1 g; the stall speed is the
  airspeed where the static lift coefficient ``aero/fwland/CL-static`` peaks, searched until
  the angle of attack passes the blend angle a0 by 3 deg (or 60 s);
- **static thrust**: on the ground, held by friction 5 (and brakes), full throttle, after 3 s;
- **rest**: 3 s on the ground at zero throttle: the CG height, the pitch and the pitot's height;
- **calm approach** and the **nominal launch** through fwland's own simulator
  (:func:`fwland.sim.scenarios.nominal_draw`, :func:`fwland.sim.simulator.simulate`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from fwland.sim.airframes import N_PER_LBF, Airframe
from fwland.sim.session import FT_M, Session

DEG = math.pi / 180.0


def _session(af: Airframe) -> Any:
    return Session(af, af.physics_dt_s, 0).fdm


def _start_air(fdm: Any, v_m_s: float, h_m: float = 100.0) -> None:
    fdm["ic/h-agl-ft"] = h_m / FT_M
    fdm["ic/vt-fps"] = v_m_s / FT_M
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/theta-rad"] = 0.03
    fdm.run_ic()


@dataclass
class _Hold:
    """Pitch/throttle/wings-level hold (elevator +1 = nose down, aileron +1 = roll right)."""

    v_ref_m_s: float
    h_ref_m: float
    throttle: float | None = None  # fixed throttle, or None for the airspeed loop
    theta_max_rad: float = 30.0 * DEG
    thr_int: float = 0.5
    h_int: float = 0.0
    speed_on_pitch: bool = False
    theta_int: float = 0.05

    def step(self, fdm: Any, dt: float) -> None:
        h = fdm["position/h-agl-ft"] * FT_M
        hdot = -fdm["velocities/v-down-fps"] * FT_M
        v = fdm["velocities/vt-fps"] * FT_M
        theta = fdm["attitude/theta-rad"]
        if self.speed_on_pitch:  # faster than wanted: pitch up
            e = v - self.v_ref_m_s
            self.theta_int = min(max(self.theta_int + 0.02 * e * dt, -0.2), 0.4)
            theta_cmd = self.theta_int + 0.04 * e
        else:
            self.h_int = min(max(self.h_int + (self.h_ref_m - h) * dt, -30.0), 30.0)
            theta_cmd = 0.03 + 0.05 * (self.h_ref_m - h) - 0.08 * hdot + 0.02 * self.h_int
        theta_cmd = min(max(theta_cmd, -0.3), self.theta_max_rad)
        elev = 2.0 * (theta - theta_cmd) + 0.4 * fdm["velocities/q-rad_sec"]
        fdm["fcs/elevator-cmd-norm"] = min(max(elev, -1.0), 1.0)
        ail = -1.5 * fdm["attitude/phi-rad"] - 0.3 * fdm["velocities/p-rad_sec"]
        fdm["fcs/aileron-cmd-norm"] = min(max(ail, -1.0), 1.0)
        if self.throttle is None:
            self.thr_int = min(max(self.thr_int + 0.05 * (self.v_ref_m_s - v) * dt, 0.0), 1.0)
            thr = self.thr_int + 0.1 * (self.v_ref_m_s - v)
        else:
            thr = self.throttle
        fdm["fcs/throttle-cmd-norm"] = min(max(thr, 0.0), 1.0)


def _run(fdm: Any, hold: _Hold, seconds: float) -> int:
    dt = fdm.get_delta_t()
    n = round(seconds / dt)
    for _ in range(n):
        hold.step(fdm, dt)
        fdm.run()
    return n


@dataclass(frozen=True)
class Trim:
    """Level flight at ``speed_m_s``: held or not, and the averaged trim values."""

    speed_m_s: float
    held: bool
    dh_max_m: float
    dv_max_m_s: float
    throttle: float
    alpha_deg: float
    elevator_cmd: float


def level_trim(af: Airframe, speed_m_s: float) -> Trim:
    """Level-flight trim at ``speed_m_s`` (module docstring)."""
    fdm = _session(af)
    _start_air(fdm, speed_m_s)
    hold = _Hold(speed_m_s, 100.0)
    _run(fdm, hold, 25.0)
    dh = dv = 0.0
    thr = alpha = elev = 0.0
    dt = fdm.get_delta_t()
    n = round(10.0 / dt)
    for _ in range(n):
        hold.step(fdm, dt)
        fdm.run()
        dh = max(dh, abs(fdm["position/h-agl-ft"] * FT_M - 100.0))
        dv = max(dv, abs(fdm["velocities/vt-fps"] * FT_M - speed_m_s))
        thr += fdm["fcs/throttle-pos-norm"]
        alpha += fdm["aero/alpha-deg"]
        elev += fdm["fcs/elevator-cmd-norm"]
    return Trim(speed_m_s, dh <= 2.0 and dv <= 1.0, dh, dv, thr / n, alpha / n, elev / n)


def climb_rate_m_s(af: Airframe, speed_m_s: float) -> float:
    """Mean climb rate (m/s) at full throttle holding ``speed_m_s`` on pitch (last 10 of 25 s)."""
    fdm = _session(af)
    _start_air(fdm, speed_m_s)
    hold = _Hold(speed_m_s, 100.0, throttle=1.0, speed_on_pitch=True)
    _run(fdm, hold, 15.0)
    h0 = fdm["position/h-agl-ft"] * FT_M
    _run(fdm, hold, 10.0)
    return (fdm["position/h-agl-ft"] * FT_M - h0) / 10.0


@dataclass(frozen=True)
class Stall:
    """The idle slow-down: airspeed and static C_L at the C_L peak, and its angle of attack."""

    speed_m_s: float
    cl_max: float
    alpha_deg: float


def stall(af: Airframe, a0_rad: float) -> Stall:
    """Idle slow-down with height hold (module docstring); ``a0_rad`` the model's blend angle."""
    fdm = _session(af)
    _start_air(fdm, af.cruise_speed_m_s)
    hold = _Hold(af.cruise_speed_m_s, 100.0)
    _run(fdm, hold, 5.0)
    hold.throttle = 0.0
    hold.theta_max_rad = 45.0 * DEG
    best = (-1.0, math.nan, math.nan)
    dt = fdm.get_delta_t()
    for _ in range(round(60.0 / dt)):
        hold.step(fdm, dt)
        fdm.run()
        alpha = fdm["aero/alpha-rad"]
        if alpha > a0_rad + 3.0 * DEG:
            break
        cl = fdm["aero/fwland/CL-static"]
        if cl > best[0]:
            best = (cl, fdm["velocities/vt-fps"] * FT_M, math.degrees(alpha))
    return Stall(best[1], best[0], best[2])


def touch_height_ft(fdm: Any) -> float:
    """CG height (ft) at which the lowest contact just touches level ground (zero attitude)."""
    n = int(fdm["gear/num-units"])
    zs = []
    for i in range(n):
        for prefix in (f"gear/unit[{i}]", f"contact/unit[{i}]"):
            try:
                zs.append(fdm[f"{prefix}/z-position"])
                break
            except KeyError:
                continue
    return (fdm["inertia/cg-z-in"] - min(zs)) / 12.0


def rest_on_ground(fdm: Any, seconds: float = 3.0, u_m_s: float = 0.0) -> None:
    """Start just above the ground at zero attitude and let the model settle on its contacts."""
    fdm["ic/h-agl-ft"] = touch_height_ft(fdm) + 0.01
    fdm["ic/u-fps"] = u_m_s / FT_M
    fdm["ic/theta-deg"] = 0.0
    fdm.run_ic()
    for _ in range(round(seconds / fdm.get_delta_t())):
        fdm.run()


def static_thrust(af: Airframe) -> tuple[float, float]:
    """(thrust N, rpm) at full throttle on the ground, held by friction 5 and brakes."""
    sess = Session(af, af.physics_dt_s, 0)
    fdm = sess.fdm
    rest_on_ground(fdm, 1.0)
    for pre in sess.contact_prefix:
        fdm[f"{pre}/static_friction_coeff"] = 5.0
        fdm[f"{pre}/dynamic_friction_coeff"] = 5.0
    if sess.pm.hasNode("fcs/left-brake-cmd-norm"):
        fdm["fcs/left-brake-cmd-norm"] = fdm["fcs/right-brake-cmd-norm"] = 1.0
    fdm["fcs/throttle-cmd-norm"] = 1.0
    for _ in range(round(3.0 / fdm.get_delta_t())):
        fdm.run()
    return float(fdm["propulsion/engine/thrust-lbs"]) * N_PER_LBF, float(
        fdm["propulsion/engine/propeller-rpm"]
    )


@dataclass(frozen=True)
class Rest:
    """At rest on the ground: CG height (m), pitch (deg), the pitot tip's height (m) and the
    contacts' total load over the weight."""

    cg_height_m: float
    pitch_deg: float
    pitot_height_m: float
    load_over_weight: float


def rest(af: Airframe) -> Rest:
    """3 s on the ground at zero throttle (module docstring)."""
    fdm = _session(af)
    rest_on_ground(fdm, 3.0)
    h = fdm["position/h-agl-ft"] * FT_M
    theta = fdm["attitude/theta-rad"]
    rx, _ry, rz = af.pitot_position_m
    down = -math.sin(theta) * rx + math.cos(theta) * rz  # FRD offset, roll 0
    load = sum(fdm[f"fwland/load-{c}-n"] for c in af.contact_names)
    return Rest(h, math.degrees(theta), h - down, load / af.weight_n)


def pitot_z_for_height(af: Airframe, r: Rest, height_m: float) -> float:
    """The pitot's body z (FRD, m) that puts it ``height_m`` above the ground when parked."""
    theta = math.radians(r.pitch_deg)
    rx = af.pitot_position_m[0]
    return (r.cg_height_m - height_m + math.sin(theta) * rx) / math.cos(theta)
