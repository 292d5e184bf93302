"""The stepping loop of one flight: JSBSim sub-steps, the pilot at its control rate, the recorder.

Once per output sample: record the state row; feed the vehicle's launch detector (hand launches
with launch detection on) and ask it at 50 Hz; every ``div``-th sample update the pilot and write
its commands (the hand's stroke every sample while held); write the gusts and fwland's own
surface-layer turbulence at the current height (the mean wind profile is applied by JSBSim every
physics step, docs/world.md); then run the phase's JSBSim steps (free flight, near or on the
ground, parked: see :mod:`fwland.sim.simulator` for the rates). The loop is the simulator's
Python cost per JSBSim step (``scripts/bench_sim.py``), hence the bound property handles and
the inlined state update.
"""

from __future__ import annotations

import math
import operator
import time
from array import array
from dataclasses import dataclass

import numpy as np

from fwland.detector.launch import FLYING
from fwland.sim.errors import SimulationDiverged, SimulationTimeout
from fwland.sim.pilot import State
from fwland.sim.plans import Plan
from fwland.sim.session import (
    FT_M,
    LBF_N,
    N_STATE,
    R_MERIDIAN_M,
    R_PRIME_M,
    SLUG_KG,
    STATE_PROPS,
    Commands,
    Session,
)
from fwland.sim.world import (
    JSBSIM_TURBULENCE_FLOOR_M,
    REFERENCE_HEIGHT_M,
    TURBULENCE_FADE_TOP_M,
    SurfaceTurbulence,
)


@dataclass(frozen=True)
class WindInputs:
    """What the loop writes per sample on top of JSBSim's mean wind: the 1-cosine gust series
    at 10 m (m/s, one per sample), the profile's z0, the direction the air moves to, and fwland's
    own surface-layer turbulence (None: off)."""

    gust_m_s: np.ndarray
    u10_m_s: float
    z0_m: float
    to_north: float
    to_east: float
    turbulence: SurfaceTurbulence | None
    w20_fps: float = 0.0  # JSBSim's Milspec 20 ft wind (0: its turbulence is off)


#: Rest (docs/scenarios.md; also the truth's rest, :mod:`fwland.sim.record`): translation only.
REST_GROUNDSPEED_M_S = 0.1
REST_VZ_M_S = 0.05
REST_HOLD_S = 0.5
#: Blow-up guard: any state outside these bounds means the integration diverged.
MAX_SPEED_M_S = 150.0
MAX_HEIGHT_M = 5000.0


@dataclass
class Recording:
    """The recorded rows, flat (JSBSim units; each row :data:`fwland.sim.session.STATE_PROPS`
    then per contact WOW, AGL and load: ``n_columns`` doubles) and when the vehicle had
    stopped (nan: never)."""

    rows: array
    n_columns: int
    n_contacts: int
    t_stopped_s: float
    jsbsim_steps: int = 0  # after the prime, preroll not counted


#: The lowest contact's height above which a flight is free (m): the physics runs at its air
#: rate there (fwland.sim.simulator.PhysicsRates) and is back at the contact rate well before
#: a contact can touch (a 3 m/s sink covers 2 m in 0.7 s).
FREE_FLIGHT_AGL_M = 2.0


def fly(
    sess: Session,
    plan: Plan,
    wind: WindInputs,
    steps: tuple[tuple[int, int, int], int],
    rate_hz: float,
    timeout_s: float | None,
) -> Recording:
    """The loop, once per sample: record, the launch detector, every ``div``-th sample the pilot
    and its commands, the gusts and turbulence, then the phase's JSBSim steps (``steps =
    ((contact, air, rest), div)``: sub-steps per sample near or on the ground or in the hand,
    in free flight, parked; chosen at each control step, the step changes through
    :meth:`Session.set_step`)."""
    (sub_contact, sub_air, sub_rest), div = steps
    multirate = not (sub_contact == sub_air == sub_rest)
    sub = sub_contact
    k = len(sess.af.contact_names)
    getters = [sess.getter(n) for n in STATE_PROPS]
    getters += [sess.getter(f"{pre}/WOW") for pre in sess.contact_prefix]
    getters += [sess.getter(f"{pre}/AGL-ft") for pre in sess.contact_prefix]
    getters += [sess.getter(f"fwland/load-{name}-n") for name in sess.af.contact_names]
    cmd = Commands(sess)
    run = sess.fdm.run
    pilot = plan.pilot
    st = State()
    dt = 1.0 / rate_hz
    wow = slice(N_STATE, N_STATE + k)
    agl = slice(N_STATE + k, N_STATE + 2 * k)
    gust = wind.gust_m_s
    gusty = bool(np.any(gust != 0.0))
    turb = wind.turbulence
    z0, to_n, to_e, u10 = wind.z0_m, wind.to_north, wind.to_east, wind.u10_m_s
    z0_eps = 1.0001 * z0  # as the fwland world system: never exactly zero
    inv_ln = 1.0 / math.log(REFERENCE_HEIGHT_M / z0)
    inv_fade = 1.0 / (TURBULENCE_FADE_TOP_M - JSBSIM_TURBULENCE_FLOOR_M)
    w_jsb_prev = -1.0
    last_gust = (0.0, 0.0, 0.0)  # JSBSim's gust inputs start at zero
    launch = plan.launch
    f_scale = LBF_N / (sess.get("inertia/mass-slugs") * SLUG_KG)  # as sim.record's f_*
    deadline = math.inf if timeout_s is None else time.perf_counter() + timeout_s
    rows = array("d")
    t_end, t_rest, rest_since = plan.t_max_s, math.nan, math.nan
    hand_live = True
    n_steps = 0
    # Prime: forces of sample 0 already include the pilot's first commands (the hand).
    _observe([g() for g in getters], st, 0.0, wow, agl)
    pilot.update(st)
    cmd.write(pilot)
    cmd.write_hand(pilot)
    sess.fdm.suspend_integration()
    run()
    sess.fdm.resume_integration()
    update = pilot.update
    # flat doubles: no list of lists to convert after the run (fromlist: 2x extend's speed)
    append = rows.fromlist
    max_h_ft, max_v_fps = MAX_HEIGHT_M / FT_M, MAX_SPEED_M_S / FT_M
    call = operator.call
    for i in range(len(gust)):
        row = list(map(call, getters))  # a third faster than a list comprehension
        append(row)
        t = i * dt
        if not (-16.0 < row[2] < max_h_ft and row[3] < max_v_fps):  # NaN fails too
            raise SimulationDiverged(
                f"{sess.af.name}: state blew up at t = {t:.3f} s "
                f"(height {row[2] * FT_M} m, airspeed {row[3] * FT_M} m/s)"
            )
        if launch is not None:
            f = (row[13] * f_scale, row[14] * f_scale, row[15] * f_scale)
            gs = math.hypot(row[7] * FT_M, row[8] * FT_M)
            launch.push(f, row[22], gs, max(row[wow]) > 0.0)
            if i % (2 * div) == 0 and launch.check(t, row[19], row[20], row[21]) == FLYING:
                pilot.launch_detected(t)
                launch = None  # done: the motor runs
        if i % div == 0:
            # _observe() inlined: this is the simulator's Python cost per control step.
            st.t_s = t
            st.north_m = row[0] * R_MERIDIAN_M
            st.east_m = row[1] * R_PRIME_M
            st.h_m = row[2] * FT_M
            st.h_lc_m = min(row[agl]) * FT_M
            st.va = row[3] * FT_M
            st.vn, st.ve, st.vd = row[7] * FT_M, row[8] * FT_M, row[9] * FT_M
            st.p, st.q, st.r, st.phi, st.theta, st.psi = row[16:22]
            st.alpha = row[4]
            st.on_ground = on_ground = max(row[wow]) > 0.0
            update(st)
            cmd.write(pilot)
            if hand_live:
                cmd.write_hand(pilot)
                hand_live = pilot.held
            # The run ends a while after the vehicle has stopped (the truth's rest, :mod:`record`).
            if on_ground and not pilot.held and _stopped(st):
                if math.isnan(rest_since):
                    rest_since = t
                if math.isnan(t_rest) and t - rest_since >= REST_HOLD_S - 1e-9:
                    t_rest = t
                    t_end = min(t_end, t + plan.after_stop_s)
            else:
                rest_since = math.nan
            if multirate:  # the phase's rate until the next control step
                if hand_live or on_ground:
                    s_i = sub_contact if math.isnan(rest_since) else sub_rest
                else:
                    s_i = sub_air if st.h_lc_m > FREE_FLIGHT_AGL_M else sub_contact
                if s_i != sub:
                    sub = s_i
                    sess.set_step(dt / sub)
            if t >= t_end - 1e-9:
                break
        elif hand_live:
            pilot.hand_sample(t)  # the stroke's force every sample
            cmd.write_hand(pilot)
            hand_live = pilot.held
        if gusty or turb is not None:
            h = row[2] * FT_M
            factor = inv_ln * math.log((h if h > z0_eps else z0_eps) / z0)
            g_n = g_e = g_d = 0.0
            if gusty:
                g = gust[i] * factor
                g_n, g_e = g * to_n, g * to_e
            if turb is not None:
                # JSBSim's Milspec above 20 ft, fwland's own below 10 ft, cross-faded between
                s_f = (h - JSBSIM_TURBULENCE_FLOOR_M) * inv_fade
                w_jsb = 1.0 if s_f >= 1.0 else 0.0 if s_f <= 0.0 else math.sqrt(s_f)
                if w_jsb != w_jsb_prev:
                    cmd.w20(wind.w20_fps * w_jsb)
                    w_jsb_prev = w_jsb
                if w_jsb < 1.0:
                    w_own = math.sqrt(1.0 - w_jsb * w_jsb)
                    # speed through the frozen field: relative to the mean air, not to the
                    # gusts themselves (that would bias the process towards lulls)
                    u_mean = u10 * factor
                    v_rel = math.hypot(row[7] * FT_M - u_mean * to_n, row[8] * FT_M - u_mean * to_e)
                    tn, te, td = turb.step(i, h, v_rel)
                    g_n, g_e, g_d = g_n + w_own * tn, g_e + w_own * te, w_own * td
            if g_n != last_gust[0] or g_e != last_gust[1] or g_d != last_gust[2]:
                cmd.gust_n(g_n / FT_M)
                cmd.gust_e(g_e / FT_M)
                cmd.gust_d(g_d / FT_M)
                last_gust = (g_n, g_e, g_d)
        n_steps += sub
        for _ in range(sub):
            run()
        if time.perf_counter() > deadline:
            raise SimulationTimeout(
                f"{sess.af.name}: over {timeout_s} s wall clock at t = {t:.1f} s"
            )
    return Recording(rows, len(getters), k, t_rest, n_steps)


def _observe(row: list[float], st: State, t: float, wow: slice, agl: slice) -> bool:
    """Fill the pilot's state from one recorded row (SI); returns on_ground."""
    st.t_s = t
    st.north_m = row[0] * R_MERIDIAN_M
    st.east_m = row[1] * R_PRIME_M
    st.h_m = row[2] * FT_M
    st.h_lc_m = min(row[agl]) * FT_M
    st.va = row[3] * FT_M
    st.vn, st.ve, st.vd = row[7] * FT_M, row[8] * FT_M, row[9] * FT_M
    st.p, st.q, st.r = row[16], row[17], row[18]
    st.phi, st.theta, st.psi = row[19], row[20], row[21]
    st.alpha = row[4]
    st.on_ground = max(row[wow]) > 0.0
    return st.on_ground


def _stopped(st: State) -> bool:
    return st.vn * st.vn + st.ve * st.ve < REST_GROUNDSPEED_M_S**2 and abs(st.vd) < REST_VZ_M_S
