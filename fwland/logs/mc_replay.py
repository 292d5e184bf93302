"""Replay a multicopter or VTOL log through PX4's multicopter land detector (docs/replay.md).

Orchestration only, like :mod:`fwland.logs.replay` for fixed wings: the profile from the log's
version (:func:`choose_mc_profile`), the log's own LNDMC_* / MPC_* / COM_DISARM_* values unless
overridden (:func:`mc_log_params`), the inputs mapped (:mod:`fwland.logs.mc_topics`) and held
on the detector's cycle clock with the detector's start state read from the log
(:mod:`fwland.logs.mc_cycles`), the detector run, and every logged stage transition and
auto-disarm compared (:mod:`fwland.logs.mc_compare`). :func:`replay_mc` is a pure function of
the parsed log and the options, so a runner can call it per log in parallel.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from fwland.core.errors import FwlandError, ParamError
from fwland.core.grid import grid_points, validate_grid
from fwland.core.params import ParamSet, canonical_name, make_params
from fwland.core.profiles_mc import (
    DEFAULT_MC_PROFILE,
    MC_PROFILES,
    MulticopterProfile,
    get_mc_profile,
    mc_profile_for_version,
)
from fwland.detector.mc_fast import run_mc_fast, run_mc_grid
from fwland.detector.mc_inputs import MulticopterInputs
from fwland.detector.mc_model import McOutput
from fwland.logs import mc_cycles, mc_logged, mc_topics, topics, ulog
from fwland.logs.mc_compare import (
    Causes,
    StageMatch,
    compare_disarms,
    compare_stages,
    takeoff_cause,
)
from fwland.logs.replay import ParamOrigin
from fwland.logs.replay_compare import DEFAULT_TOLERANCE_S, grid_rows
from fwland.logs.vehicle import VehicleKind

#: Parameter families a multicopter replay takes from the log.
MC_LOG_PARAM_PREFIXES = ("LNDMC_", "MPC_", "COM_DISARM_")


@dataclass(frozen=True)
class McReplayResult:
    """Everything one multicopter / VTOL replay produced (see :func:`replay_mc`). Times in the
    comparison are s since log start; ``inputs.t_s`` is s since boot (``start_s`` apart)."""

    meta: topics.LogMeta
    vehicle: VehicleKind
    profile: MulticopterProfile
    profile_reason: str
    params: ParamSet
    param_origins: tuple[ParamOrigin, ...]
    clock: mc_cycles.Clock
    inputs: MulticopterInputs
    start: mc_cycles.StartState
    output: McOutput
    log_topics: mc_topics.McLogTopics
    reference: mc_logged.McLogReference
    matches: tuple[StageMatch, ...]
    disarms: tuple[StageMatch, ...]
    tolerance_s: float
    grid: Mapping[str, tuple[float, ...]]
    grid_rows: tuple[dict[str, Any], ...]
    notes: tuple[str, ...]
    start_us: int

    @property
    def t_log_s(self) -> Any:
        """The cycle times in s since log start."""
        return (self.clock.t_us - self.start_us) / 1e6

    @property
    def agrees(self) -> bool:
        """Every logged transition and auto-disarm reproduced, nothing extra."""
        return all(m.ok for m in (*self.matches, *self.disarms))

    def logged_at_cycles(self, stage: str) -> Any:
        """The logged ``stage`` (1.0 / 0.0) held at the cycles; nan before its first sample."""
        ref = self.reference
        if stage not in ref.stages:
            return np.full(self.clock.t_us.shape, np.nan)
        idx = np.searchsorted(ref.t_us, self.clock.t_us, side="right") - 1
        vals = ref.stages[stage]
        return np.where(idx >= 0, vals[np.maximum(idx, 0)], np.nan)


def choose_mc_profile(
    meta: topics.LogMeta, tables: Mapping[Any, Any], requested: str = "auto"
) -> tuple[MulticopterProfile, str]:
    """The multicopter profile for a log and a one-line reason: ``requested`` as given, else
    from the firmware version (:func:`~fwland.core.profiles_mc.mc_profile_for_version`), else
    from the parameters and topics that define each release."""
    if requested != "auto":
        return get_mc_profile(requested), "chosen with --profile"
    if meta.px4_version is not None:
        prof = mc_profile_for_version(meta.version_text)
        return prof, f"{meta.version_text} (PX4 {prof.px4_release})"
    params = meta.params
    if "LNDMC_TRIG_TIME" in params:
        new = ("vehicle_thrust_setpoint", 0) in tables
        name = "px4-mc-1.16" if new else "px4-mc-1.13"
        why = "vehicle_thrust_setpoint (v1.14+)" if new else "no vehicle_thrust_setpoint"
        return MC_PROFILES[name], f"no version; LNDMC_TRIG_TIME (v1.12-v1.17) and {why}"
    for param, name in (("LNDMC_LOW_T_THR", "px4-mc-1.10"), ("LNDMC_THR_RANGE", "px4-mc-1.8")):
        if param in params:
            return MC_PROFILES[name], f"no version; {param} ({MC_PROFILES[name].px4_release})"
    return MC_PROFILES[DEFAULT_MC_PROFILE], "no version and no release-specific LNDMC_*: default"


def mc_log_params(
    meta: topics.LogMeta, profile: MulticopterProfile, overrides: Mapping[str, float]
) -> tuple[ParamSet, tuple[ParamOrigin, ...], tuple[str, ...]]:
    """The detector parameters: the log's values of every parameter the profile has, then
    ``overrides``; their origins; notes (LNDMC_* the release does not have, in-flight changes)."""
    names = set(profile.params)
    from_log = {k: v for k, v in meta.params.items() if k in names}
    notes = [
        f"{k} = {v:g} in the log is not a {profile.name} parameter: ignored"
        for k, v in sorted(meta.params.items())
        if k.startswith("LNDMC_") and k not in names
    ]
    notes += [
        f"{name} changed in flight to {val:g} at {t:.2f} s: the replay uses the initial value"
        for t, name, val in meta.changed_params
        if name in names
    ]
    try:
        base = make_params(profile.name, from_log)
        params = base.with_values(dict(overrides)) if overrides else base
    except ParamError as exc:
        raise FwlandError(f"the log's parameters do not fit {profile.name}: {exc}") from exc
    set_names = {canonical_name(n, profile.name) for n in overrides}
    origins = tuple(
        ParamOrigin(
            n,
            float(params[n]),
            "--set" if n in set_names else "log" if n in from_log else "default",
        )
        for n in profile.params
    )
    return params, origins, tuple(notes)


def replay_mc(
    raw: ulog.RawLog,
    vehicle: VehicleKind,
    *,
    profile: str = "auto",
    overrides: Mapping[str, float] | None = None,
    grid: Mapping[str, Sequence[float]] | None = None,
    tolerance_s: float = DEFAULT_TOLERANCE_S,
) -> McReplayResult:
    """Replay a parsed multicopter / VTOL log (module docstring)."""
    if not tolerance_s > 0:
        raise FwlandError(f"--tolerance must be > 0 s, got {tolerance_s!r}")
    meta = replace(ulog.log_meta(raw), vehicle_type=vehicle.kind)
    prof, reason = choose_mc_profile(meta, raw.tables, profile)
    notes: list[str] = []
    if profile != "auto":
        auto, auto_reason = choose_mc_profile(meta, raw.tables)
        if auto.name != prof.name:
            notes.append(f"the log looks like {auto.name} ({auto_reason})")
    params, origins, pnotes = mc_log_params(meta, prof, dict(overrides or {}))
    axes = validate_grid(grid, prof.name) if grid else {}
    log_topics = mc_topics.mc_topics(raw.tables, prof.name, raw.params, vtol=vehicle.kind == "VTOL")
    reference = mc_logged.mc_reference(raw.tables, raw.start_us, raw.messages, log_topics.armed)
    dt_us, why = mc_cycles.cycle_interval_us(prof, raw.params)
    clock = mc_cycles.cycle_clock(log_topics, dt_us, why)
    auto_disarms = [raw.start_us + round(d.t_s * 1e6) for d in reference.disarms if d.auto]
    inputs, cnotes = mc_cycles.cycle_table(log_topics, clock, auto_disarms)
    start = mc_cycles.start_state(log_topics, reference, inputs, raw.start_us)
    out = run_mc_fast(inputs, params, start.start)
    t_log = (clock.t_us - raw.start_us) / 1e6
    feeds = {"setpoint": log_topics.setpoint} if log_topics.setpoint is not None else {}
    causes = Causes(inputs, out, params, prof, start.start, t_log, log_topics.vtol, feeds)
    matches = compare_stages(reference, out, t_log, start.start, raw.start_us, tolerance_s, causes)
    disarms = compare_disarms(reference, out, t_log, tolerance_s, causes)
    rows = _grid_rows(inputs, params, axes, start, reference, t_log, raw.start_us, tolerance_s)
    if reference.source == "none":
        notes.append("no vehicle_land_detected and no takeoff/landing messages: nothing to compare")
    elif reference.source != "vehicle_land_detected":
        notes.append("vehicle_land_detected not logged: only landed, from the commander's messages")
    if log_topics.vtol:
        notes.append(_vtol_note(inputs, t_log))
    return McReplayResult(
        meta=meta,
        vehicle=vehicle,
        profile=prof,
        profile_reason=reason,
        params=params,
        param_origins=origins,
        clock=clock,
        inputs=inputs,
        start=start,
        output=out,
        log_topics=log_topics,
        reference=reference,
        matches=matches,
        disarms=disarms,
        tolerance_s=tolerance_s,
        grid=axes,
        grid_rows=rows,
        notes=(*meta.notes, *notes, *pnotes, *cnotes),
        start_us=raw.start_us,
    )


def _vtol_note(inputs: MulticopterInputs, t_log: Any) -> str:
    fw = ~np.asarray(inputs.rotary_wing)
    edges = np.diff(np.concatenate(([0], fw.astype(np.int8), [0])))
    spans = [
        f"{t_log[a]:.2f}-{t_log[min(b, fw.size - 1)]:.2f} s"
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True)
    ]
    where = ", ".join(spans) or "never"
    return (
        "VTOL: multicopter stages only in hover (vehicle_status.vehicle_type); fixed-wing flight "
        f"{where} (maybe landed and landed = not armed, no free fall); the fixed-wing detector "
        "is never run on a VTOL"
    )


def _grid_rows(
    inputs: MulticopterInputs,
    params: ParamSet,
    axes: Mapping[str, tuple[float, ...]],
    start: mc_cycles.StartState,
    ref: mc_logged.McLogReference,
    t_log: Any,
    start_us: int,
    tol_s: float,
) -> tuple[dict[str, Any], ...]:
    """grid.csv rows: the fixed-wing replay's columns
    (:func:`fwland.logs.replay_compare.grid_rows`)."""
    if not axes:
        return ()
    points = grid_points(params, axes)
    gout = run_mc_grid(inputs, points, start.start)
    logged_ref = landed_reference(ref, start_us, float(t_log[0]))
    idx = np.searchsorted(logged_ref.t_s, t_log, side="right") - 1
    init = np.nan if logged_ref.initial_landed is None else float(logged_ref.initial_landed)
    logged = np.where(idx >= 0, logged_ref.landed[np.maximum(idx, 0)], init)

    @dataclass(frozen=True)
    class _Shifted:  # the grid output on the log's clock
        t_s: Any
        points: tuple[ParamSet, ...]
        landed: Any
        disarm: Any

    shifted = _Shifted(t_log, gout.points, gout.landed, gout.disarm)
    col = {q: p for p, q in enumerate(gout.points)}

    def cause(i: int, point: ParamSet) -> str:
        p = col[point]
        return takeoff_cause(inputs, bool(gout.ground_contact[i, p]), i, point)

    return grid_rows(shifted, axes, logged, logged_ref, tol_s, cause)


def landed_reference(
    ref: mc_logged.McLogReference, start_us: int, t0_s: float
) -> topics.LogReference:
    """The logged landed state as the fixed-wing replay's :class:`~fwland.logs.topics.LogReference`
    (for the shared grid.csv columns); transitions after ``t0_s`` only."""
    if "landed" not in ref.stages:
        return topics.LogReference("none", None, (), np.empty(0), np.empty(0))
    t = (ref.t_us - start_us) / 1e6
    landed = ref.stages["landed"]
    trs = tuple(tr for tr in topics.transitions_from_series(t, landed, ref.source) if tr.t_s > t0_s)
    return topics.LogReference(ref.source, bool(landed[0] > 0.5), trs, t, landed)
