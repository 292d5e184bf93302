"""How a multicopter replay is compared with the log: every logged transition of the stages
(ground contact, maybe landed, landed, free fall) matched with a reconstructed one
(:func:`compare_stages`), the condition that caused each reconstructed one
(:class:`Causes`), and the auto-disarm (:func:`compare_disarms`).

Matching is the fixed-wing replay's rule (docs/replay.md), per stage and direction: nearest
first; a pair within the tolerance is reproduced, pairs up to
:data:`~fwland.logs.replay_compare.PAIR_WINDOW_S` apart are shown side by side, the rest are
missed or extra. Logged transitions at or before the first cycle are the start state, not
compared. Times are seconds since log start.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fwland.core.params import ParamSet
from fwland.core.profiles_mc import MulticopterProfile
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import F32, McOutput, McStart, thresholds
from fwland.logs.mc_logged import STAGES, McLogReference
from fwland.logs.mc_topics import Series
from fwland.logs.replay_compare import PAIR_WINDOW_S

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class StageMatch:
    """One row of the comparison; ``diff_s = replay_s - logged_s`` when both exist."""

    stage: str  # a stage of STAGES, or "disarm"
    change: str  # "1->0" or "0->1" ("disarm" for the disarm rows)
    logged_s: float | None
    replay_s: float | None
    ok: bool
    cause: str = ""  # the reconstructed transition's cause
    note: str = ""  # "", "outside tolerance", "missed", "extra", ...

    @property
    def diff_s(self) -> float | None:
        if self.logged_s is None or self.replay_s is None:
            return None
        return self.replay_s - self.logged_s


def transitions(
    t_s: FloatArray, values: npt.ArrayLike, before: bool | None
) -> list[tuple[float, bool]]:
    """(time, new value) of each change of a 0/1 series; ``before``: the value before the first
    sample (a change at the first sample when it differs), None: no change there."""
    v = np.asarray(values) > 0.5
    out = (
        []
        if before is None or v.size == 0 or bool(v[0]) == before
        else [(float(t_s[0]), bool(v[0]))]
    )
    idx = np.flatnonzero(v[1:] != v[:-1]) + 1
    out += [(float(t_s[i]), bool(v[i])) for i in idx]
    return out


def _match(
    stage: str,
    logged: Sequence[tuple[float, bool]],
    replay: Sequence[tuple[float, bool]],
    tol_s: float,
) -> list[tuple[str, float | None, float | None, bool, str]]:
    free = list(replay)
    rows: list[tuple[str, float | None, float | None, bool, str]] = []
    for t_l, to in logged:
        change = "0->1" if to else "1->0"
        cands = [x for x in free if x[1] == to]
        best = min(cands, key=lambda x: abs(x[0] - t_l), default=None)
        if best is None or abs(best[0] - t_l) > max(PAIR_WINDOW_S, tol_s):
            rows.append((change, t_l, None, False, "missed"))
            continue
        free.remove(best)
        ok = abs(best[0] - t_l) <= tol_s
        rows.append((change, t_l, best[0], ok, "" if ok else "outside tolerance"))
    rows += [("0->1" if to else "1->0", None, t, False, "extra") for t, to in free]
    return rows


def compare_stages(
    ref: McLogReference,
    out: McOutput,
    t_log_s: FloatArray,
    start: McStart,
    start_us: int,
    tol_s: float,
    causes: Causes,
) -> tuple[StageMatch, ...]:
    """Every logged transition of every stage after the first cycle, matched (module docstring)."""
    t0 = float(t_log_s[0])
    t_ref = (ref.t_us - start_us) / 1e6
    before = {
        "ground_contact": start.ground_contact,
        "maybe_landed": start.maybe_landed,
        "landed": start.landed,
        "freefall": False,
    }
    rows: list[StageMatch] = []
    for stage in STAGES:
        if stage not in ref.stages:
            continue
        values = ref.stages[stage]
        # commander messages are transitions themselves (the first one too)
        first = None if ref.source == "vehicle_land_detected" else not bool(values[0] > 0.5)
        logged = [x for x in transitions(t_ref, values, first) if x[0] > t0 + 1e-9]
        replay = transitions(t_log_s, getattr(out, stage), before[stage])
        for change, t_l, t_r, ok, note in _match(stage, logged, replay, tol_s):
            cause = "" if t_r is None else causes.of(stage, change == "0->1", t_r)
            rows.append(StageMatch(stage, change, t_l, t_r, ok, cause, note))
    return tuple(sorted(rows, key=_time))


def _time(m: StageMatch) -> tuple[float, int]:
    t = m.logged_s if m.logged_s is not None else m.replay_s
    return (t if t is not None else math.nan, (*STAGES, "disarm").index(m.stage))


def compare_disarms(
    ref: McLogReference, out: McOutput, t_log_s: FloatArray, tol_s: float, causes: Causes
) -> tuple[StageMatch, ...]:
    """The replay's auto-disarms against the logged disarms: a logged auto-disarm must be
    reproduced within ``tol_s``; a replay auto-disarm before a logged disarm of another kind
    (RC switch, command), or with none logged, is extra."""
    fired = [float(t_log_s[i]) for i in np.flatnonzero(out.disarm)]
    rows = []
    for d in ref.disarms:
        near = [t for t in fired if abs(t - d.t_s) <= max(PAIR_WINDOW_S, tol_s)]
        if d.auto:
            best = min(near, key=lambda t: abs(t - d.t_s), default=None)
            if best is None:
                rows.append(
                    StageMatch("disarm", "disarm", d.t_s, None, False, "", f"missed ({d.how})")
                )
                continue
            fired.remove(best)
            ok = abs(best - d.t_s) <= tol_s
            rows.append(
                StageMatch(
                    "disarm",
                    "disarm",
                    d.t_s,
                    best,
                    ok,
                    causes.disarm(best),
                    f"by {d.how}" + ("" if ok else ", outside tolerance"),
                )
            )
        else:
            early = [t for t in fired if t < d.t_s - tol_s]
            if not early:
                rows.append(
                    StageMatch(
                        "disarm",
                        "disarm",
                        d.t_s,
                        None,
                        True,
                        "",
                        f"{d.how}: no auto-disarm before it",
                    )
                )
            fired = [t for t in fired if t > d.t_s + tol_s or t in early]
    rows += [
        StageMatch("disarm", "disarm", None, t, False, causes.disarm(t), "extra") for t in fired
    ]
    return tuple(rows)


class Causes:
    """Names the condition that made a reconstructed transition, from the run's own flags."""

    def __init__(
        self,
        inputs: MulticopterInputs,
        out: McOutput,
        params: ParamSet,
        profile: MulticopterProfile,
        start: McStart,
        t_log_s: FloatArray,
        vtol: bool,
        feeds: Mapping[str, Series] | None = None,
    ) -> None:
        self.inp, self.out, self.p, self.pf, self.t = inputs, out, params, profile, t_log_s
        self.thr = thresholds(params)
        self.vtol = vtol
        ld_prev = np.concatenate(([start.landed], out.landed[:-1]))
        ml_prev = np.concatenate(([start.maybe_landed], out.maybe_landed[:-1]))
        wide = {"landed": ld_prev, "maybe_landed": ml_prev}.get(profile.widening)
        self.widened = wide if wide is not None else np.zeros(inputs.n, bool)
        self.gate_open = ~inputs.climb_rate_control | ld_prev | ml_prev | out.in_descend
        self.feeds = {k: f" ({s.source} at {s.rate_hz:.3g} Hz)" for k, s in (feeds or {}).items()}

    def _k(self, t_s: float) -> int:
        return int(np.searchsorted(self.t, t_s - 1e-9))

    def _gc_parts(self, k: int) -> dict[str, tuple[bool, str]]:
        inp, o, thr = self.inp, self.out, self.thr
        z = float(F32(thr.z_vel_m_s * F32(2.5))) if self.widened[k] else float(thr.z_vel_m_s)
        vz, zd = abs(float(inp.vz_m_s[k])), abs(float(inp.z_deriv_m_s[k]))
        age = float(inp.lpos_age_s[k])
        stale = (
            ""
            if age < 1.0
            else f", local position {'never received' if math.isnan(age) else 'stale'}"
        )
        vxy = math.hypot(float(inp.vx_m_s[k]), float(inp.vy_m_s[k]))
        parts = {
            "low thrust": (
                bool(o.low_thrust[k]),
                self._thrust(k, o.low_thrust_ceiling_norm[k], "low-thrust"),
            ),
            "no vertical movement": (
                not o.vertical_movement[k],
                f"|vz| {vz:.3f}, |z_deriv| {zd:.3f} vs {z:.3f} m/s{stale}",
            ),
            "no horizontal movement": (
                not o.horizontal_movement[k],
                f"|v_xy| {vxy:.2f} vs {float(thr.xy_vel_m_s):.2f} m/s",
            ),
        }
        if inp.climb_rate_control[k]:
            sp = float(inp.vz_sp_m_s[k])
            held = "" if self.gate_open[k] else ", maybe landed and landed no longer hold"
            parts["descent commanded"] = (
                bool(self.gate_open[k]),
                f"setpoint vz {sp:.3f} vs {self._descent_threshold():.3f} m/s"
                + (" (none read)" if math.isnan(sp) else "")
                + self.feeds.get("setpoint", "")
                + held,
            )
        if self.pf.range_sensor_rules and inp.range_sensor.any():
            parts["close to ground"] = (
                bool(o.close_to_ground_or_skipped[k]),
                f"range sensor {float(inp.dist_bottom_m[k]):.2f} m vs 1 m",
            )
        return parts

    def _thrust(self, k: int, ceiling: float, name: str) -> str:
        th = float(self.inp.thrust_norm[k])
        op = "<=" if th <= ceiling else ">"
        return f"thrust {th:.4f} {op} {name} ceiling {float(ceiling):.4f}"

    def _descent_threshold(self) -> float:
        rule, thr = self.pf.descent_rule, self.thr
        if rule == "z_vel":
            return float(F32(F32(1.1) * thr.z_vel_m_s))
        if rule == "fixed":
            return self.pf.descent_vz_fixed_m_s
        return float(F32(0.9) * max(thr.land_speed_m_s, F32(0.1)))

    def _ml_parts(self, k: int) -> dict[str, tuple[bool, str]]:
        inp, o, thr = self.inp, self.out, self.thr
        lim = float(thr.rot_rad_s) * (2.5 if self.widened[k] else 1.0)
        rate = math.hypot(float(inp.wx_rad_s[k]), float(inp.wy_rad_s[k]))
        parts = {
            "minimal thrust": (
                bool(o.minimal_thrust[k]),
                self._thrust(k, o.minimal_thrust_ceiling_norm[k], "minimal-thrust"),
            ),
            "no rotation": (
                not o.rotational_movement[k],
                f"|w_xy| {math.degrees(rate):.1f} vs {math.degrees(lim):.1f} deg/s",
            ),
            "no free fall": (not o.freefall[k], "free fall"),
        }
        vest = float(inp.lpos_age_s[k]) < 1.0 and bool(inp.v_z_valid[k])
        if vest:
            parts["ground contact"] = (bool(o.ground_contact[k]), "the ground-contact stage")
        else:
            parts["8 s of minimal thrust"] = (True, "no vertical estimate: minimal thrust for 8 s")
        if self.vtol:
            parts["hover"] = (bool(inp.rotary_wing[k]), "fixed-wing flight (VTOL)")
        return parts

    def of(self, stage: str, rise: bool, t_s: float) -> str:
        """The cause of ``stage`` becoming ``rise`` at ``t_s`` (a cycle time)."""
        k = self._k(t_s)
        armed = self.out.armed
        if stage == "landed":
            if not rise:
                return "disarmed" if not armed[k] else "maybe landed fell (same cycle)"
            return self._held(k, np.asarray(self.out.maybe_landed), "maybe landed")
        if stage == "freefall":
            a = float(
                np.sqrt(
                    self.inp.ax_m_s2[k] ** 2 + self.inp.ay_m_s2[k] ** 2 + self.inp.az_m_s2[k] ** 2
                )
            )
            return f"|specific force| {a:.2f} m/s^2 vs {float(self.thr.ffall_acc_m_s2):.2f}"
        parts_of = self._gc_parts if stage == "ground_contact" else self._ml_parts
        raw = np.asarray(
            self.out.ground_contact_raw if stage == "ground_contact" else self.out.maybe_landed_raw
        )
        if not rise:
            bad = [f"{n}: {txt}" for n, (ok, txt) in parts_of(k).items() if not ok]
            return "; ".join(bad) or "?"
        j = k
        while j > 0 and raw[j - 1]:
            j -= 1
        if j == 0:
            return "held since the first cycle"
        if not armed[j]:
            return f"disarmed at {self.t[j]:.3f} s"
        before, at = parts_of(j - 1), parts_of(j)
        flipped = [f"{n} ({at[n][1]})" for n in at if at[n][0] and not before.get(n, (True, ""))[0]]
        what = " & ".join(flipped) or "conditions"
        return f"{what} from {self.t[j]:.3f} s, held {self.t[k] - self.t[j]:.3f} s"

    def _held(self, k: int, cond: npt.NDArray[np.bool_], name: str) -> str:
        j = k
        while j > 0 and cond[j - 1]:
            j -= 1
        return f"{name} held {self.t[k] - self.t[j]:.3f} s (from {self.t[j]:.3f} s)"

    def disarm(self, t_s: float) -> str:
        """Why the replay's commander disarmed at ``t_s``."""
        k = self._k(t_s)
        ld = np.asarray(self.out.landed)
        if ld[k]:
            j = k
            while j > 0 and ld[j - 1]:
                j -= 1
            return (
                f"landed from {self.t[j]:.3f} s + COM_DISARM_LAND {self.p['COM_DISARM_LAND']:g} s"
            )
        return f"no takeoff since arming + COM_DISARM_PRFLT {self.p['COM_DISARM_PRFLT']:g} s"


def takeoff_cause(inputs: MulticopterInputs, ground_contact: bool, k: int, point: ParamSet) -> str:
    """The condition(s) that end maybe landed at cycle ``k`` for a grid point (its thresholds on
    the held inputs; the hover thrust as the detector holds it): the first takeoff's cause."""
    thr = thresholds(point)
    prof_hte = point.get("MPC_USE_HTE", 0.0) == 1.0
    valid = np.flatnonzero(inputs.hte_valid[: k + 1]) if prof_hte else np.zeros(0, np.int64)
    hover = F32(inputs.hte_hover_thrust_norm[valid[-1]]) if valid.size else thr.thr_hover
    if inputs.climb_rate_control[k]:
        ceiling = F32(thr.thr_min + (hover - thr.thr_min) * thr.min_factor)
    else:
        ceiling = F32(thr.manthr_min + F32(0.01))
    names = []
    if F32(inputs.thrust_norm[k]) > ceiling:
        names.append("minimal thrust")
    rate = math.hypot(float(inputs.wx_rad_s[k]), float(inputs.wy_rad_s[k]))
    if rate > float(thr.rot_rad_s) * 2.5:
        names.append("rotation")
    if not ground_contact:
        names.append("ground contact")
    if not inputs.rotary_wing[k]:
        names.append("fixed-wing flight")
    return "+".join(names) or "other"
