"""From the recorded rows to the flight's :class:`~fwland.core.trace.Trace`
(docs/scenarios.md).

Truth: ``on_ground`` = any contact (wheel or structure) has weight on it, read per contact
(``gear/wow`` ignores STRUCTURE); ``held`` = in the thrower's hand (before release);
``airborne`` = neither. ``t_touchdown_s`` = first on_ground sample after an airborne one;
``t_rest_s`` = the first instant at which the vehicle has been at rest (ground speed < 0.1 m/s
and |vz| < 0.05 m/s: translation only) for 0.5 s, counted only off the hand; the rocking after
it is ``meta["rocking_p95_rad_s"]`` (p95 of the body-rate norm after rest). A runway takeoff
records its takeoff start as ``t_throw_s`` and its lift-off as ``t_release_s`` (the metrics'
"takeoff starts" and "free of the ground"), and the runway clamp per sample.
``f_*`` is the ideal IMU at the CG: all non-gravitational forces (aero, thrust, ground, hand)
over mass; ``a_*`` is the kinematic NED acceleration ``R_nb f + g``. ``pitot_flow_m_s`` is the
airflow along the pitot (body x) at the pitot's position: the ground velocity of that point
minus the wind at its own height (the mean and gusts follow the log law there instead of at
the CG, docs/world.md). ``meta`` records the flight's provenance and a few measured facts
(touchdown, slide, release, lift-off, the mean wind at the pitot) for ``events.json``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fwland.core.trace import Trace, Vibration
from fwland.sensing.sensors import body_to_ned
from fwland.sim.airframes import Airframe, get_airframe
from fwland.sim.draws import HandLaunchDraw, LoiterDraw, RunwayTakeoffDraw, ScenarioDraw
from fwland.sim.loop import (
    REST_GROUNDSPEED_M_S,
    REST_HOLD_S,
    REST_VZ_M_S,
    Recording,
)
from fwland.sim.pilot_hand import HandLaunchPilot
from fwland.sim.pilot_modes import RunwayTakeoffPilot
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
from fwland.sim.world import log_law_factors, wind_to_unit


def _rotate_body_to_ned(
    f: np.ndarray, phi: np.ndarray, theta: np.ndarray, psi: np.ndarray
) -> np.ndarray:
    """Rotate body vectors ``(n, 3)`` to NED with 3-2-1 Euler angles ``(n,)``."""
    return np.stack(body_to_ned(f[:, 0], f[:, 1], f[:, 2], phi, theta, psi), axis=1)


def pitot_flow(
    af: Airframe,
    draw: ScenarioDraw,
    col: dict[str, np.ndarray],
    v_ned: np.ndarray,
    wind_ned: np.ndarray,
    gust_m_s: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Airflow along the pitot axis at the pitot (m/s) and the pitot's height (m), ``(n,)``.

    The wind there is the recorded total wind with the mean and gusts moved from the CG's
    height to the pitot's (same direction, log-law factor of each height); the pitot moves with
    the ground velocity plus the rotation ``w x r``.
    """
    phi, theta, psi = col["attitude/phi-rad"], col["attitude/theta-rad"], col["attitude/psi-rad"]
    rx, ry, rz = af.pitot_position_m
    n = phi.size
    down = body_to_ned(np.full(n, rx), np.full(n, ry), np.full(n, rz), phi, theta, psi)[2]
    h_cg = col["position/h-agl-ft"] * FT_M
    h_pitot = h_cg - down
    w = draw.values.wind
    z0 = draw.values.surface.z0_m
    to_n, to_e = wind_to_unit(w)
    u = (w.wind_u10_m_s + gust_m_s[:n]) * (log_law_factors(h_pitot, z0) - log_law_factors(h_cg, z0))
    air_n = v_ned[:, 0] - (wind_ned[:, 0] + u * to_n)
    air_e = v_ned[:, 1] - (wind_ned[:, 1] + u * to_e)
    air_d = v_ned[:, 2] - wind_ned[:, 2]
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    body_x = ct * cp * air_n + ct * sp * air_e - st * air_d  # first row of R_bn
    q, r = col["velocities/q-rad_sec"], col["velocities/r-rad_sec"]
    return np.asarray(body_x + q * rz - r * ry), np.asarray(h_pitot)


def first_rest_s(t: np.ndarray, rest: np.ndarray, hold_s: float = REST_HOLD_S) -> float:
    """First time at which ``rest`` has been true for ``hold_s`` (docs/scenarios.md), nan if
    never."""
    start = math.nan
    for i in np.flatnonzero(rest):
        if i == 0 or not rest[i - 1]:
            start = t[i]
        if t[i] - start >= hold_s - 1e-9:
            return float(t[i])
    return math.nan


def _hand_times(plan: Plan) -> tuple[float, float]:
    """Throw and release times as flown (the samples at which the forces switched)."""
    p = plan.pilot
    if isinstance(p, HandLaunchPilot):
        return p.t_throw_flown_s, p.t_release_flown_s
    return math.nan, math.nan


#: A lift-off is the start of the first airborne stretch at least this long (s): a hop of a few
#: centimetres in a gust just before it is part of the ground roll, not a takeoff and a landing.
LIFTOFF_MIN_AIRBORNE_S = 1.0


def _runway_times(
    plan: Plan, t: np.ndarray, on_ground: np.ndarray
) -> tuple[float, float, np.ndarray, bool]:
    """A runway takeoff's start, lift-off, the runway clamp per sample and whether it failed
    (never lifted off for good, or the pilot saw it back on the ground)."""
    p = plan.pilot
    clamp = np.zeros(t.size, dtype=bool)
    if not isinstance(p, RunwayTakeoffPilot):
        return math.nan, math.nan, clamp, False
    t0 = plan.t_throw_s
    t_lift = math.nan
    air = ~on_ground & (t >= t0)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], air.astype(np.int8), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        if t[b - 1] - t[a] >= LIFTOFF_MIN_AIRBORNE_S - 1e-9:
            t_lift = float(t[a])
            break
    t_clamp_off = p.t_clamp_off_s if math.isfinite(p.t_clamp_off_s) else math.inf
    clamp = (t >= t0) & (t < t_clamp_off)
    return t0, t_lift, clamp, bool(p.failed or math.isnan(t_lift))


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
    rates_hz: tuple[float, tuple[float, float, float], float],
    g_m_s2: float,
    mass_kg: float,
    vibration: Vibration | None = None,
    gust: np.ndarray | None = None,
) -> Trace:
    """The trace of a recorded flight; ``rates_hz``: (sample, physics (contact, air, rest),
    control) rates;
    ``gust``: the loop's gust series at 10 m (m/s per sample; None: none)."""
    rate_hz = rates_hz[0]
    data = np.frombuffer(rec.rows, dtype=np.float64).reshape(-1, rec.n_columns)
    n, k = data.shape[0], rec.n_contacts
    af = get_airframe(draw.key.airframe)
    t = np.arange(n) / rate_hz
    col = {name: data[:, i] for i, name in enumerate(STATE_PROPS)}
    fb = data[:, 13:16] * (LBF_N / mass_kg)
    phi, theta, psi = col["attitude/phi-rad"], col["attitude/theta-rad"], col["attitude/psi-rad"]
    a_ned = _rotate_body_to_ned(fb, phi, theta, psi)
    a_ned[:, 2] += g_m_s2
    on_ground = data[:, N_STATE : N_STATE + k].max(axis=1) > 0.0
    t_throw, t_release = _hand_times(plan)
    held = t < t_release if math.isfinite(t_release) else np.zeros(n, bool)
    rw_start, rw_lift, runway_clamp, rw_failed = _runway_times(plan, t, on_ground)
    if math.isfinite(rw_start):
        t_throw, t_release = rw_start, rw_lift
    airborne = ~on_ground & ~held
    v = data[:, 7:10] * FT_M
    wind_ned = data[:, 10:13] * FT_M
    rates = data[:, 16:19]
    rest = (
        (np.hypot(v[:, 0], v[:, 1]) < REST_GROUNDSPEED_M_S)
        & (np.abs(v[:, 2]) < REST_VZ_M_S)
        & on_ground
        & ~held
    )
    g_series = np.zeros(n) if gust is None else np.asarray(gust, dtype=np.float64)
    flow, h_pitot = pitot_flow(af, draw, col, v, wind_ned, g_series)
    # a runway takeoff's touchdown can only follow its lift-off (a hop in the roll is none)
    i_td = _first_after(on_ground, airborne & (t >= rw_lift if math.isfinite(rw_lift) else True))
    pilot = plan.pilot
    fields: dict[str, Any] = {
        "t_s": t,
        "north_m": col["position/lat-geod-rad"] * R_MERIDIAN_M,
        "east_m": col["position/long-gc-rad"] * R_PRIME_M,
        "height_agl_m": col["position/h-agl-ft"] * FT_M,
        "lowest_contact_agl_m": data[:, N_STATE + k : N_STATE + 2 * k].min(axis=1) * FT_M,
        "airspeed_true_m_s": col["velocities/vtrue-fps"] * FT_M,
        "pitot_flow_m_s": flow,
        "alpha_rad": col["aero/alpha-rad"],
        "beta_rad": col["aero/beta-rad"],
        "air_density_kg_m3": col["atmosphere/rho-slugs_ft3"] * SLUG_FT3_KG_M3,
        "v_north_m_s": v[:, 0],
        "v_east_m_s": v[:, 1],
        "v_down_m_s": v[:, 2],
        "wind_north_m_s": wind_ned[:, 0],
        "wind_east_m_s": wind_ned[:, 1],
        "wind_down_m_s": wind_ned[:, 2],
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
        "runway_clamp": runway_clamp,
        "contact_load_n": data[:, N_STATE + 2 * k : N_STATE + 3 * k],
        "contact_names": af.contact_names,
    }
    failed = bool(getattr(pilot, "failed", False)) or rw_failed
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
        vibration=vibration,
    )
    meta = _meta(draw, plan, trace, rates_hz, i_td)
    meta["jsbsim_steps"] = rec.jsbsim_steps
    meta["t_stopped_s"] = rec.t_stopped_s
    meta["rocking_p95_rad_s"] = rocking_p95_rad_s(trace)
    parked = trace.on_ground & ~trace.held
    meta["pitot_height_parked_m"] = float(np.median(h_pitot[parked])) if parked.any() else math.nan
    return trace.replace(meta=meta)


def rocking_p95_rad_s(trace: Trace) -> float:
    """p95 of the body-rate norm after rest while parked (rad/s; a runway takeoff's parked time
    ends at its start): how much a parked airframe keeps rocking; nan without a rest."""
    if not math.isfinite(trace.t_rest_s):
        return math.nan
    after = (trace.t_s >= trace.t_rest_s) & trace.on_ground & ~trace.held
    if math.isfinite(trace.t_throw_s):
        after &= trace.t_s < trace.t_throw_s
    w = np.sqrt(trace.p_rad_s[after] ** 2 + trace.q_rad_s[after] ** 2 + trace.r_rad_s[after] ** 2)
    return float(np.percentile(w, 95)) if w.size else math.nan


def _meta(
    draw: ScenarioDraw,
    plan: Plan,
    tr: Trace,
    rates_hz: tuple[float, tuple[float, float, float], float],
    i_td: int,
) -> dict[str, Any]:
    """Provenance and a few measured facts of the flight (JSON-serialisable). The run key and
    the flags the sensors need are typed fields of the trace, not entries here."""
    hand = isinstance(draw.values, HandLaunchDraw)
    rate_hz, physics_hz, control_hz = rates_hz
    meta: dict[str, Any] = {
        "draw": draw.flat(),
        "jsbsim_version": JSBSIM_VERSION,
        "rate_hz": rate_hz,
        "physics_rate_hz": physics_hz[0],  # near or on the ground (the finest)
        "physics_rates_hz": dict(zip(("contact", "air", "rest"), physics_hz, strict=True)),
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
        t_motor = getattr(plan.pilot, "t_motor_s", plan.t_motor_s)
        meta["motor_start_s"] = t_motor if math.isfinite(t_motor) else math.inf
        launch = plan.launch
        meta["launch_detected_s"] = launch.t_detected_s if launch is not None else math.nan
    if isinstance(draw.values, RunwayTakeoffDraw):
        meta["liftoff_s"] = tr.t_release_s
        if math.isfinite(tr.t_release_s):
            i_lift = min(int(np.searchsorted(tr.t_s, tr.t_release_s)), tr.n - 1)
            meta["liftoff_airspeed_m_s"] = float(tr.airspeed_true_m_s[i_lift])
            i0 = int(np.searchsorted(tr.t_s, tr.t_throw_s))
            meta["ground_roll_m"] = float(
                math.hypot(tr.north_m[i_lift] - tr.north_m[i0], tr.east_m[i_lift] - tr.east_m[i0])
            )
        rc = np.flatnonzero(tr.runway_clamp)
        meta["runway_clamp_off_s"] = float(tr.t_s[rc[-1]]) if rc.size else math.nan
    if hand and math.isfinite(tr.t_release_s):
        i_rel = int(np.searchsorted(tr.t_s, tr.t_release_s))
        i_rel = min(i_rel, tr.n - 1)
        meta["release_airspeed_m_s"] = float(tr.airspeed_true_m_s[i_rel])
        meta["release_groundspeed_m_s"] = float(tr.groundspeed_m_s[i_rel])
        after = tr.airspeed_true_m_s[i_rel:]
        meta["min_airspeed_after_release_m_s"] = float(after.min()) if after.size else math.nan
        meta["max_alpha_after_release_deg"] = math.degrees(float(tr.alpha_rad[i_rel:].max()))
    return meta
