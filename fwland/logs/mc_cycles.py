"""A multicopter log's inputs held on the detector's cycle clock, and the detector's start state.

:func:`cycle_clock` steps the firmware's cycle (PX4 runs the multicopter detector once per
``vehicle_local_position`` publication: every EKF2_PREDICT_US, nominally 100 Hz, from v1.11;
a fixed 50 Hz before) anchored at the first logged local position. :func:`cycle_table` holds
every topic's last logged value at each cycle (the
:class:`~fwland.detector.mc_inputs.MulticopterInputs` table, ``t_s`` in seconds since boot: the
detector compares some timestamps with PX4's boot), and :func:`start_state` reads the state
the on-board detector and commander were in when logging started (docs/replay.md).

Two topics are not plain holds, because PX4 reads them only when a new message arrives:

- ``hover_thrust_estimate``: the detector keeps the last *valid* message's hover thrust and
  timestamp; re-reading the held message is the same (``hte_age_s`` is its exact age).
- the descent setpoint: read only while climb-rate control is on; while it is off PX4 sets
  ``in_descend`` False and does not read. When climb-rate control comes back, a message that
  arrived meanwhile is read at once, but the one read before it is not read again, so
  ``in_descend`` stays False until the next message: those cycles get ``vz_sp_m_s`` NaN.

Ages: the logger writes at most one sample per logging interval, so the local position's age is
the smallest one consistent with the log (``max(0, t - t_logged - interval)``, as in
:mod:`fwland.logs.topics`), the setpoint's likewise.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fwland.core.errors import InputFileError
from fwland.core.profiles_mc import MulticopterProfile
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import McStart
from fwland.logs.mc_logged import McLogReference
from fwland.logs.mc_topics import (
    SPARSE_INTERVAL_S,
    IntArray,
    McLogTopics,
    Series,
    Substitution,
)
from fwland.logs.topics import AUTO_DISARM_WINDOW_S


@dataclass(frozen=True)
class Clock:
    """The cycle clock: ``t_us`` (n,) microseconds since boot, its interval and why."""

    t_us: IntArray
    dt_us: int
    reason: str

    @property
    def rate_hz(self) -> float:
        return 1e6 / self.dt_us


def cycle_interval_us(profile: MulticopterProfile, params: Mapping[str, float]) -> tuple[int, str]:
    """The detector's cycle interval and where it came from."""
    if profile.rate_hz == 100.0 and params.get("EKF2_PREDICT_US", 0) > 0:
        us = int(params["EKF2_PREDICT_US"])
        return us, f"one cycle per local position, EKF2_PREDICT_US = {us} us"
    us = round(1e6 / profile.rate_hz)
    why = "fixed rate" if profile.rate_hz != 100.0 else "nominal 100 Hz (no EKF2_PREDICT_US)"
    return us, f"{profile.name}: {why}"


def cycle_clock(topics: McLogTopics, dt_us: int, reason: str) -> Clock:
    """Cycles every ``dt_us`` anchored at the first local position (else the first thrust),
    from the first cycle at which thrust, local position, rates, specific force, armed and
    climb-rate control have all been logged (a log's first samples are their values when
    logging began) to the last local position or thrust sample."""
    required = [
        s
        for s in (topics.thrust, topics.lpos, topics.gyro, topics.accel, topics.armed)
        if s is not None
    ]
    if topics.control is not None:
        required.append(topics.control)
    first = max(int(s.t_us[0]) for s in required)
    ends = [int(topics.thrust.t_us[-1])]
    if topics.lpos is not None:
        ends.append(int(topics.lpos.t_us[-1]))
    last = max(ends)
    anchor = int((topics.lpos or topics.thrust).t_us[0])
    k0 = -((anchor - first) // dt_us)  # ceil((first - anchor) / dt)
    k1 = (last - anchor) // dt_us
    if k1 < k0:
        raise InputFileError(
            "the log has no time span where thrust, local position, rates, specific force and "
            "the armed state were all logged"
        )
    return Clock(anchor + np.arange(k0, k1 + 1, dtype=np.int64) * dt_us, dt_us, reason)


def _held(s: Series, t_us: IntArray, name: str, before: float) -> Any:
    idx = np.searchsorted(s.t_us, t_us, side="right") - 1
    vals = s.values[name]
    return np.where(idx >= 0, vals[np.maximum(idx, 0)], before)


def _index(s: Series, t_us: IntArray) -> IntArray:
    return np.asarray(np.searchsorted(s.t_us, t_us, side="right") - 1, dtype=np.int64)


def _age_s(s: Series, t_us: IntArray, smallest: bool) -> Any:
    """Age (s) of the held sample; nan before the first. ``smallest``: minus the logging
    interval (the smallest age consistent with a sub-sampled log)."""
    idx = _index(s, t_us)
    age = (t_us - s.t_us[np.maximum(idx, 0)]) / 1e6
    if smallest:
        age = np.maximum(age - s.interval_s, 0.0)
    return np.where(idx >= 0, age, np.nan)


def cycle_table(
    topics: McLogTopics, clock: Clock, auto_disarms_us: Sequence[int] = ()
) -> tuple[MulticopterInputs, tuple[str, ...]]:
    """The detector-cycle table of the log, and notes on what the holds could not know.

    ``auto_disarms_us``: times of the logged disarms PX4's own auto-disarm made (the
    commander's message says so). The armed input stays armed for up to
    :data:`AUTO_DISARM_WINDOW_S` after each (until the next logged arming), so the replay's
    commander can reproduce it instead of being disarmed by the log.
    """
    t = clock.t_us
    n = t.size
    notes: list[str] = []
    cols: dict[str, Any] = {"t_s": t / 1e6, "thrust_norm": _held(topics.thrust, t, "thrust", 0)}
    lp = topics.lpos
    if lp is None:
        zero = np.zeros(n)
        cols.update(vx_m_s=zero, vy_m_s=zero, vz_m_s=zero, lpos_age_s=np.full(n, np.nan))
    else:
        for src, dst in (("vx", "vx_m_s"), ("vy", "vy_m_s"), ("vz", "vz_m_s")):
            cols[dst] = _held(lp, t, src, np.nan)
        if "z_deriv" in lp.values:
            cols["z_deriv_m_s"] = _held(lp, t, "z_deriv", np.nan)
        for k in ("v_xy_valid", "v_z_valid", "xy_valid", "z_valid"):
            cols[k] = _held(lp, t, k, 0.0) > 0.5
        cols["lpos_age_s"] = _age_s(lp, t, smallest=True)
        if "dist_bottom" in lp.values:
            cols["dist_bottom_m"] = _held(lp, t, "dist_bottom", np.nan)
            cols["dist_bottom_valid"] = _held(lp, t, "dist_bottom_valid", 0.0) > 0.5
        if "range_sensor" in lp.values:
            cols["range_sensor"] = _held(lp, t, "range_sensor", 0.0) > 0.5
    for s, names, rest in (
        (topics.gyro, ("wx_rad_s", "wy_rad_s", "wz_rad_s"), (0.0, 0.0, 0.0)),
        (topics.accel, ("ax_m_s2", "ay_m_s2", "az_m_s2"), (0.0, 0.0, -9.80665)),
    ):
        for ax, name, value in zip("xyz", names, rest, strict=True):
            cols[name] = np.full(n, value) if s is None else _held(s, t, ax, np.nan)
    cols["armed"] = _armed_input(topics.armed, t, auto_disarms_us)
    climb = (
        np.ones(n, bool) if topics.control is None else _held(topics.control, t, "climb", 1) > 0.5
    )
    cols["climb_rate_control"] = climb
    if topics.hte is not None:
        cols["hte_hover_thrust_norm"] = _held(topics.hte, t, "hover", np.nan)
        cols["hte_valid"] = _held(topics.hte, t, "valid", 0.0) > 0.5
        cols["hte_age_s"] = np.nan_to_num(_age_s(topics.hte, t, smallest=False), nan=0.0)
    if topics.setpoint is not None:
        cols["vz_sp_m_s"] = _setpoint_read(topics.setpoint, t, climb)
        cols["vz_sp_age_s"] = np.nan_to_num(_age_s(topics.setpoint, t, smallest=True), nan=0.0)
        notes += _sparse_setpoint(topics.setpoint, t, climb)
    st = topics.status
    if topics.vtol and st is not None:
        cols["rotary_wing"] = ~(_held(st, t, "fixed_wing", 0.0) > 0.5)
    return MulticopterInputs.from_columns(cols), tuple(notes)


def _armed_input(armed: Series | None, t_us: IntArray, auto_disarms_us: Sequence[int]) -> Any:
    """The armed input held at the cycles, kept armed after logged auto-disarms (see
    :func:`cycle_table`)."""
    if armed is None:
        return np.ones(t_us.shape, bool)
    a = _held(armed, t_us, "armed", 0) > 0.5
    window_us = round(AUTO_DISARM_WINDOW_S * 1e6)
    for d_us in auto_disarms_us:
        later = armed.t_us[(armed.t_us > d_us) & (armed.values["armed"] > 0.5)]
        until = min(d_us + window_us, int(later[0]) if later.size else d_us + window_us)
        a[(t_us >= d_us) & (t_us < until)] = True
    return a


def _setpoint_read(s: Series, t_us: IntArray, climb: Any) -> Any:
    """The setpoint the detector evaluates each cycle (module docstring): the held value, NaN
    from each return of climb-rate control until a message newer than the last cycle that read
    one (the first stretch is read as logged: the detector ran before logging began)."""
    vz = _held(s, t_us, "vz", np.nan)
    idx = _index(s, t_us)
    msg_t = np.where(idx >= 0, s.t_us[np.maximum(idx, 0)], np.iinfo(np.int64).min)
    on = np.asarray(climb, bool)
    starts = np.flatnonzero(on & ~np.concatenate(([True], on[:-1])))  # a run of "on" after "off"
    out = np.array(vz, dtype=np.float64)
    ends = np.flatnonzero(on & ~np.concatenate((on[1:], [False])))  # last cycle of each run
    for k in starts:
        prev_runs = ends[ends < k]
        last_read = t_us[prev_runs[-1]] if prev_runs.size else None
        if last_read is None:
            continue
        stale = msg_t[k:] <= last_read  # no message since the last cycle that read one
        n_stale = int(np.argmin(stale)) if not stale.all() else stale.size
        run_end = int(ends[ends >= k][0]) + 1
        out[k : min(k + n_stale, run_end)] = np.nan
    return out


def _sparse_setpoint(s: Series, t_us: IntArray, climb: Any) -> list[str]:
    on = np.asarray(climb, bool)
    if not on.any():
        return []
    span_s = on.sum() * float(np.median(np.diff(t_us))) / 1e6 if t_us.size > 1 else 0.0
    inside = np.isin(np.searchsorted(t_us, s.t_us, side="right") - 1, np.flatnonzero(on))
    if span_s > SPARSE_INTERVAL_S and inside.sum() < span_s / SPARSE_INTERVAL_S:
        return [
            f"{s.source}: {int(inside.sum())} samples in {span_s:.1f} s of climb-rate control: "
            "the descent setpoint is mostly unknown there (held)"
        ]
    return []


# --------------------------------------------------------------------------- the start state


@dataclass(frozen=True)
class StartState:
    """The detector's start and how it was read from the log."""

    start: McStart
    description: str


def start_state(
    topics: McLogTopics, ref: McLogReference, inputs: MulticopterInputs, start_us: int
) -> StartState:
    """The state PX4's detector and commander were in at the first cycle (docs/replay.md):

    - the stages: the last ``vehicle_land_detected`` sample at or before the first cycle (a
      log's first sample of a topic is its value when logging began); without one, PX4's boot;
    - armed at the first cycle: armed since ``vehicle_status.armed_time`` (else since the first
      cycle), taken off since arming when ``vehicle_status.takeoff_time`` is after it (else
      when the stages say flying).
    """
    t0_us = round(float(inputs.t_s[0]) * 1e6)
    parts = []
    gc = ml = ld = True
    if ref.source == "vehicle_land_detected":
        k = int(np.searchsorted(ref.t_us, t0_us, side="right")) - 1
        if k >= 0:
            st = {s: bool(v[k] > 0.5) for s, v in ref.stages.items()}
            gc = st.get("ground_contact", True)
            ml = st.get("maybe_landed", True)
            ld = st.get("landed", True)
            when = (int(ref.t_us[k]) - start_us) / 1e6
            parts.append(
                f"stages from vehicle_land_detected at {when:.3f} s (ground_contact {int(gc)}, "
                f"maybe_landed {int(ml)}, landed {int(ld)})"
            )
    if not parts:
        parts.append("stages as at PX4's boot (landed): no vehicle_land_detected before")
    if not bool(inputs.armed[0]):
        parts.append("disarmed at the first cycle")
        return StartState(McStart(gc, ml, ld), "; ".join(parts))
    since_us, taken_off, how = _armed_since(topics.status, t0_us, not ld)
    start = McStart(gc, ml, ld, armed_since_s=since_us / 1e6, taken_off=taken_off)
    since = (since_us - start_us) / 1e6
    parts.append(f"armed since {since:.3f} s ({how}), {'' if taken_off else 'not '}taken off")
    return StartState(start, "; ".join(parts))


def _armed_since(status: Series | None, t0_us: int, flying: bool) -> tuple[int, bool, str]:
    """(arming time, taken off since, how it was read) for a log that starts armed."""
    if status is not None and "armed_time_us" in status.values:
        k = max(int(np.searchsorted(status.t_us, t0_us, side="right")) - 1, 0)
        armed = int(status.values["armed_time_us"][k])
        if 0 < armed <= t0_us:
            takeoff = int(status.values.get("takeoff_time_us", np.zeros(k + 1))[k])
            if "takeoff_time_us" in status.values:
                return armed, takeoff > armed, "vehicle_status.armed_time / takeoff_time"
            return armed, flying, "vehicle_status.armed_time; taken off = flying"
    return t0_us, flying, "not logged: the first cycle; taken off = flying"


def substitution_notes(subs: tuple[Substitution, ...]) -> tuple[str, ...]:
    """One line per substitution (the printed summary)."""
    return tuple(str(s) for s in subs)
