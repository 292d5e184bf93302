"""The stepping loop of one flight: JSBSim sub-steps, the pilot at its control rate, the recorder.

Once per output sample: record the state row, every ``div``-th sample update the pilot and write
its commands, then run ``sub`` JSBSim steps (see :mod:`fwland.sim.simulator` for the rates). The
loop is the simulator's Python cost per JSBSim step (``scripts/bench_sim.py``), hence the bound
property handles and the inlined state update.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from fwland.sim.errors import SimulationDiverged, SimulationTimeout
from fwland.sim.pilot import State
from fwland.sim.plans import Plan
from fwland.sim.session import (
    FT_M,
    N_STATE,
    R_MERIDIAN_M,
    R_PRIME_M,
    STATE_PROPS,
    Commands,
    Session,
)

#: SPEC 7 rest thresholds (also the truth's rest, :mod:`fwland.sim.record`).
REST_GROUNDSPEED_M_S = 0.1
REST_VZ_M_S = 0.05
REST_RATE_RAD_S = 0.01
REST_HOLD_S = 0.5
#: Blow-up guard: any state outside these bounds means the integration diverged.
MAX_SPEED_M_S = 150.0
MAX_HEIGHT_M = 5000.0


@dataclass
class Recording:
    """The recorded rows (JSBSim units, :data:`fwland.sim.session.STATE_PROPS` then per
    contact WOW, AGL and load) and when the vehicle had stopped (nan: never)."""

    rows: list[list[float]]
    n_contacts: int
    t_stopped_s: float


def fly(
    sess: Session,
    plan: Plan,
    wind0: np.ndarray,
    gust: np.ndarray,
    steps: tuple[int, int],
    rate_hz: float,
    timeout_s: float | None,
) -> Recording:
    """The loop, once per sample: record, every ``div``-th sample the pilot and its commands,
    then ``sub`` JSBSim steps (``steps = (sub, div)``)."""
    sub, div = steps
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
    w_hat = wind0[:2] / max(float(np.hypot(*wind0[:2])), 1e-9)
    wn = (wind0[0] + gust * w_hat[0]) / FT_M
    we = (wind0[1] + gust * w_hat[1]) / FT_M
    gusty = bool(np.any(gust != 0.0))
    deadline = math.inf if timeout_s is None else time.perf_counter() + timeout_s
    rows: list[list[float]] = []
    t_end, t_rest, rest_since = plan.t_max_s, math.nan, math.nan
    hand_live = True
    # Prime: forces of sample 0 already include the pilot's first commands (the hand).
    _observe([g() for g in getters], st, 0.0, wow, agl)
    pilot.update(st)
    cmd.write(pilot)
    cmd.write_hand(pilot)
    sess.fdm.suspend_integration()
    run()
    sess.fdm.resume_integration()
    update = pilot.update
    append = rows.append
    max_h_ft, max_v_fps = MAX_HEIGHT_M / FT_M, MAX_SPEED_M_S / FT_M
    for i in range(len(gust)):
        row = [g() for g in getters]
        append(row)
        t = i * dt
        if not (-16.0 < row[2] < max_h_ft and row[3] < max_v_fps):  # NaN fails too
            raise SimulationDiverged(
                f"{sess.af.name}: state blew up at t = {t:.3f} s "
                f"(height {row[2] * FT_M} m, airspeed {row[3] * FT_M} m/s)"
            )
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
            # The run ends a while after the vehicle has stopped (SPEC 7's rest without the
            # rate test: a light wing rocking on its contacts in turbulence may never rest).
            if on_ground and not pilot.held and _stopped(st):
                if math.isnan(rest_since):
                    rest_since = t
                if math.isnan(t_rest) and t - rest_since >= REST_HOLD_S - 1e-9:
                    t_rest = t
                    t_end = min(t_end, t + plan.after_stop_s)
            else:
                rest_since = math.nan
            if t >= t_end - 1e-9:
                break
        if gusty:
            cmd.wind_n(wn[i])
            cmd.wind_e(we[i])
        for _ in range(sub):
            run()
        if time.perf_counter() > deadline:
            raise SimulationTimeout(
                f"{sess.af.name}: over {timeout_s} s wall clock at t = {t:.1f} s"
            )
    return Recording(rows, k, t_rest)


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
