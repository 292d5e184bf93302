"""From the recorded rows to the flight's :class:`~fwland.core.trace.Trace` (SPEC 7).

Truth: ``on_ground`` = any contact (wheel or structure) has weight on it, read per contact
(``gear/wow`` ignores STRUCTURE); ``held`` = in the thrower's hand (before release);
``airborne`` = neither. ``t_touchdown_s`` = first on_ground sample after an airborne one;
``t_rest_s`` = the first instant at which the vehicle has been at rest (ground speed < 0.1 m/s,
|vz| < 0.05 m/s, every body rate < 0.01 rad/s) for 0.5 s, counted only off the hand.
``f_*`` is the ideal IMU at the CG: all non-gravitational forces (aero, thrust, ground, hand)
over mass; ``a_*`` is the kinematic NED acceleration ``R_nb f + g``. ``meta`` records the
flight's provenance and a few measured facts (touchdown, slide, release) for ``events.json``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fwland.core.trace import Trace
from fwland.sim.airframes import get_airframe
from fwland.sim.draws import HandLaunchDraw, LoiterDraw, ScenarioDraw
from fwland.sim.loop import (
    REST_GROUNDSPEED_M_S,
    REST_HOLD_S,
    REST_RATE_RAD_S,
    REST_VZ_M_S,
    Recording,
)
from fwland.sim.pilot_hand import HandLaunchPilot
from fwland.sim.plans import Plan
from fwland.sim.session import (
    FT_M,
    JSBSIM_VERSION,
    LBF_N,
    N_STATE,
    R_MERIDIAN_M,
    R_PRIME_M,
    SLUG_FT3_KG_M3,
    STATE_PROPS,
)


def _rotate_body_to_ned(
    f: np.ndarray, phi: np.ndarray, theta: np.ndarray, psi: np.ndarray
) -> np.ndarray:
    """Rotate body vectors ``(n, 3)`` to NED with 3-2-1 Euler angles ``(n,)``."""
    cf, sf, ct, s_t, cp, sp = (
        np.cos(phi),
        np.sin(phi),
        np.cos(theta),
        np.sin(theta),
        np.cos(psi),
        np.sin(psi),
    )
    x, y, z = f[:, 0], f[:, 1], f[:, 2]
    n = ct * cp * x + (sf * s_t * cp - cf * sp) * y + (cf * s_t * cp + sf * sp) * z
    e = ct * sp * x + (sf * s_t * sp + cf * cp) * y + (cf * s_t * sp - sf * cp) * z
    d = -s_t * x + sf * ct * y + cf * ct * z
    return np.stack([n, e, d], axis=1)


def first_rest_s(t: np.ndarray, rest: np.ndarray, hold_s: float = REST_HOLD_S) -> float:
    """First time at which ``rest`` has been true for ``hold_s`` (SPEC 7), nan if never."""
    start = math.nan
    for i in np.flatnonzero(rest):
        if i == 0 or not rest[i - 1]:
            start = t[i]
        if t[i] - start >= hold_s - 1e-9:
            return float(t[i])
    return math.nan


def _hand_times(plan: Plan) -> tuple[float, float]:
    """Throw and release times as flown (the control step at which the forces switched)."""
    p = plan.pilot
    if isinstance(p, HandLaunchPilot):
        return p.t_throw_flown_s, p.t_release_flown_s
    return math.nan, math.nan


def _first_after(mask: np.ndarray, after: np.ndarray) -> int:
    """Index of the first True of ``mask`` that has a True of ``after`` before it, else -1."""
    seen = np.cumsum(after) > 0
    prior = np.concatenate([[False], seen[:-1]])
    idx = np.flatnonzero(mask & prior)
    return int(idx[0]) if idx.size else -1


def build_trace(
    draw: ScenarioDraw,
    plan: Plan,
    rec: Recording,
    rates_hz: tuple[float, float, float],
    g_m_s2: float,
    mass_kg: float,
) -> Trace:
    """The trace of a recorded flight; ``rates_hz``: (sample, physics, control) rates."""
    rate_hz = rates_hz[0]
    data = np.asarray(rec.rows, dtype=np.float64)
    n, k = data.shape[0], rec.n_contacts
    t = np.arange(n) / rate_hz
    col = {name: data[:, i] for i, name in enumerate(STATE_PROPS)}
    fb = data[:, 13:16] * (LBF_N / mass_kg)
    phi, theta, psi = col["attitude/phi-rad"], col["attitude/theta-rad"], col["attitude/psi-rad"]
    a_ned = _rotate_body_to_ned(fb, phi, theta, psi)
    a_ned[:, 2] += g_m_s2
    on_ground = data[:, N_STATE : N_STATE + k].max(axis=1) > 0.0
    t_throw, t_release = _hand_times(plan)
    held = t < t_release if math.isfinite(t_release) else np.zeros(n, bool)
    airborne = ~on_ground & ~held
    v = data[:, 7:10] * FT_M
    rates = data[:, 16:19]
    rest = (
        (np.hypot(v[:, 0], v[:, 1]) < REST_GROUNDSPEED_M_S)
        & (np.abs(v[:, 2]) < REST_VZ_M_S)
        & (np.abs(rates).max(axis=1) < REST_RATE_RAD_S)
        & on_ground
        & ~held
    )
    i_td = _first_after(on_ground, airborne)
    pilot = plan.pilot
    fields: dict[str, Any] = {
        "t_s": t,
        "north_m": col["position/lat-geod-rad"] * R_MERIDIAN_M,
        "east_m": col["position/long-gc-rad"] * R_PRIME_M,
        "height_agl_m": col["position/h-agl-ft"] * FT_M,
        "lowest_contact_agl_m": data[:, N_STATE + k : N_STATE + 2 * k].min(axis=1) * FT_M,
        "airspeed_true_m_s": col["velocities/vtrue-fps"] * FT_M,
        "alpha_rad": col["aero/alpha-rad"],
        "beta_rad": col["aero/beta-rad"],
        "air_density_kg_m3": col["atmosphere/rho-slugs_ft3"] * SLUG_FT3_KG_M3,
        "v_north_m_s": v[:, 0],
        "v_east_m_s": v[:, 1],
        "v_down_m_s": v[:, 2],
        "wind_north_m_s": data[:, 10] * FT_M,
        "wind_east_m_s": data[:, 11] * FT_M,
        "wind_down_m_s": data[:, 12] * FT_M,
        "f_x_m_s2": fb[:, 0],
        "f_y_m_s2": fb[:, 1],
        "f_z_m_s2": fb[:, 2],
        "a_north_m_s2": a_ned[:, 0],
        "a_east_m_s2": a_ned[:, 1],
        "a_down_m_s2": a_ned[:, 2],
        "p_rad_s": rates[:, 0],
        "q_rad_s": rates[:, 1],
        "r_rad_s": rates[:, 2],
        "roll_rad": phi,
        "pitch_rad": theta,
        "yaw_rad": psi,
        "throttle_cmd": col["fcs/throttle-cmd-norm"],
        "on_ground": on_ground,
        "held": held,
        "airborne": airborne,
        "armed": np.ones(n, bool),
        "contact_load_n": data[:, N_STATE + 2 * k : N_STATE + 3 * k],
        "contact_names": get_airframe(draw.key.airframe).contact_names,
    }
    failed = bool(getattr(pilot, "failed", False))
    drawn = draw.values
    trace = Trace(
        **fields,
        key=draw.key,
        t_touchdown_s=float(t[i_td]) if i_td >= 0 else math.nan,
        t_rest_s=first_rest_s(t, rest),
        t_throw_s=t_throw,
        t_release_s=t_release,
        failed_launch=failed,
        launch_detection_on=isinstance(drawn, HandLaunchDraw) and drawn.launch_detection_on,
        airspeed_sensor_failed=isinstance(drawn, LoiterDraw) and drawn.airspeed_sensor_failed,
    )
    meta = _meta(draw, plan, trace, rates_hz, i_td)
    meta["t_stopped_s"] = rec.t_stopped_s
    return trace.replace(meta=meta)


def _meta(
    draw: ScenarioDraw, plan: Plan, tr: Trace, rates_hz: tuple[float, float, float], i_td: int
) -> dict[str, Any]:
    """Provenance and a few measured facts of the flight (JSON-serialisable). The run key and
    the flags the sensors need are typed fields of the trace, not entries here."""
    hand = isinstance(draw.values, HandLaunchDraw)
    rate_hz, physics_hz, control_hz = rates_hz
    meta: dict[str, Any] = {
        "draw": draw.flat(),
        "jsbsim_version": JSBSIM_VERSION,
        "rate_hz": rate_hz,
        "physics_rate_hz": physics_hz,
        "control_rate_hz": control_hz,
        "auto_takeoff": hand,
        "max_height_agl_m": float(tr.height_agl_m.max()),
    }
    if i_td >= 0:
        gs = tr.groundspeed_m_s
        meta.update(
            touchdown_sink_m_s=float(tr.v_down_m_s[max(i_td - 1, 0)]),
            touchdown_pitch_deg=math.degrees(float(tr.pitch_rad[i_td])),
            touchdown_roll_deg=math.degrees(float(tr.roll_rad[i_td])),
            touchdown_groundspeed_m_s=float(gs[i_td]),
            touchdown_airspeed_m_s=float(tr.airspeed_true_m_s[i_td]),
        )
        i_stop = i_td + int(np.argmax(gs[i_td:] < REST_GROUNDSPEED_M_S))
        if gs[i_stop] < REST_GROUNDSPEED_M_S:
            meta["slide_distance_m"] = float(
                math.hypot(
                    tr.north_m[i_stop] - tr.north_m[i_td], tr.east_m[i_stop] - tr.east_m[i_td]
                )
            )
    if hand:
        meta["motor_start_s"] = plan.t_motor_s
    if hand and math.isfinite(tr.t_release_s):
        i_rel = int(np.searchsorted(tr.t_s, tr.t_release_s))
        i_rel = min(i_rel, tr.n - 1)
        meta["release_airspeed_m_s"] = float(tr.airspeed_true_m_s[i_rel])
        meta["release_groundspeed_m_s"] = float(tr.groundspeed_m_s[i_rel])
        after = tr.airspeed_true_m_s[i_rel:]
        meta["min_airspeed_after_release_m_s"] = float(after.min()) if after.size else math.nan
        meta["max_alpha_after_release_deg"] = math.degrees(float(tr.alpha_rad[i_rel:].max()))
    return meta
