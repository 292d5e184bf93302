"""Replay a PX4 log through fwland's land detector and compare with what PX4 logged (SPEC 10).

Orchestration only: :mod:`fwland.logs.ulog` reads and resamples the log, :mod:`fwland.detector`
computes. Steps: pick the profile from the log (:func:`choose_profile`), take the log's own
LNDFW_* / COM_DISARM_* values unless overridden (:func:`log_params`), step the detector at the
profile's rate, match reconstructed transitions with the logged ones within a stated tolerance
(:func:`compare`), and, for a what-if grid, summarise every grid point (:func:`grid_rows`).
The second half of this module formats the printed comparison and writes the files.

Why a tolerance and not equality: the log holds local position at ~10 Hz and airspeed at
~1 Hz while the detector ran at ~100 Hz on unlogged samples, so the reconstructed filters see
each input up to one logging interval late (and the cycle phase is unknown to one cycle).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.errors import FwlandError, ParamError
from fwland.core.grid import grid_points, parse_assignments, parse_grid
from fwland.core.params import ParamSet, canonical_name, make_params
from fwland.core.profiles import DEFAULT_PROFILE, Profile, get_profile
from fwland.detector.grid import run_grid
from fwland.detector.inputs import DetectorInputs
from fwland.detector.reference import run_reference
from fwland.io.paramsfile import write_params_file
from fwland.logs import ulog

#: Default match tolerance (s): local position is logged at 10 Hz (0.1 s input lag at most),
#: plus cycle phase (0.01 s) and margin for a filter crossing shifted by the held input.
DEFAULT_TOLERANCE_S = 0.3
#: Profiles whose firmware counted only a physical airspeed sensor as valid (SPEC 2.2). PX4 up to
#: v1.13 filtered whatever airspeed_validated published; unknown (newer) profiles check.
_NO_SOURCE_CHECK = ("px4-1.8", "px4-1.11")
#: Parameter families the replay takes from the log (issue 7; FW_LAUN_* for the launch clamp).
_LOG_PARAM_PREFIXES = ("LNDFW_", "COM_DISARM_", "FW_LAUN_")
#: Logged and reconstructed transitions of the same kind this close (s) are shown as one pair.
PAIR_WINDOW_S = 5.0
#: A detector that boots "landed" in a log that starts "flying" takes off within this time (s).
BOOT_WINDOW_S = 2.0

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class ParamOrigin:
    """One detector parameter of the replay: its value and where it came from."""

    name: str
    value: float
    origin: str  # "log", "--set" or "default" (the profile's)


@dataclass(frozen=True)
class Match:
    """One row of the comparison. ``diff_s = replay_s - logged_s`` when both exist."""

    kind: str
    logged_s: float | None
    replay_s: float | None
    ok: bool
    cause: str = ""

    @property
    def diff_s(self) -> float | None:
        if self.logged_s is None or self.replay_s is None:
            return None
        return self.replay_s - self.logged_s


@dataclass(frozen=True)
class ReplayResult:
    """Everything one replay produced (see :func:`replay`)."""

    log: ulog.LogData
    profile: Profile
    profile_reason: str
    params: ParamSet
    param_origins: tuple[ParamOrigin, ...]
    inputs: DetectorInputs
    output: Any  # fwland.detector.model.DetectorOutput
    transitions: tuple[ulog.Transition, ...]
    matches: tuple[Match, ...]
    tolerance_s: float
    logged_landed: npt.NDArray[np.float64]  # reference held at the cycle times (nan: unknown)
    grid: Mapping[str, tuple[float, ...]]
    grid_rows: tuple[dict[str, Any], ...]
    notes: tuple[str, ...]

    @property
    def agrees(self) -> bool:
        """True when every logged transition is matched and no extra one was reconstructed."""
        return all(m.ok for m in self.matches)


# --------------------------------------------------------------------------- profile, params


def choose_profile(meta: ulog.LogMeta, requested: str = "auto") -> tuple[Profile, str]:
    """The profile for a log, and a one-line reason (SPEC 10).

    ``requested`` other than ``"auto"`` is used as given. Auto: LNDFW_TRIG_TIME exists from v1.14
    (-> px4-1.18, the closest later profile); LNDFW_VELI_MAX means the v1.8 era (-> px4-1.8);
    otherwise px4-1.11. The firmware version decides when the parameters do not.
    """
    if requested != "auto":
        return get_profile(requested), "chosen with --profile"
    v, params = meta.px4_version, meta.params
    vtext = meta.version_text
    if "LNDFW_TRIG_TIME" in params:
        why = f"{vtext}, has LNDFW_TRIG_TIME (v1.14 or later)"
        if v is not None and v < (1, 18):
            why += "; px4-1.18 is the closest profile"
        return get_profile("px4-1.18"), why
    if "LNDFW_VELI_MAX" in params:
        return get_profile("px4-1.8"), f"{vtext}, has LNDFW_VELI_MAX (v1.8 era)"
    if "LNDFW_XYACC_MAX" in params:
        why = f"{vtext}, no LNDFW_TRIG_TIME (predates v1.14)"
        if v is not None and v < (1, 11):
            why += "; v1.10 and older ran at 50 Hz, try --profile px4-1.8 to compare"
        return get_profile("px4-1.11"), why
    if v is not None:
        name = "px4-1.8" if v < (1, 9) else "px4-1.11" if v < (1, 14) else "px4-1.18"
        return get_profile(name), f"{vtext} (no LNDFW_* parameters in the log)"
    return get_profile(DEFAULT_PROFILE), "no version and no LNDFW_* parameters: the default"


def log_params(
    meta: ulog.LogMeta, profile: Profile, overrides: Mapping[str, float]
) -> tuple[ParamSet, tuple[ParamOrigin, ...], tuple[str, ...]]:
    """The detector parameters: the log's LNDFW_*/COM_DISARM_* values, then ``overrides``.

    Returns the validated set, where each value came from, and notes (log parameters the
    profile does not know, values changed in flight).
    """
    defaults = make_params(profile.name)
    from_log = {
        k: v for k, v in meta.params.items() if k.startswith(_LOG_PARAM_PREFIXES) and k in defaults
    }
    notes = [
        f"{k} = {v:g} in the log is not a {profile.name} parameter: ignored"
        for k, v in sorted(meta.params.items())
        if k.startswith(_LOG_PARAM_PREFIXES) and k not in defaults
    ]
    notes += [
        f"{name} changed in flight to {val:g} at {t:.2f} s: the replay uses the initial value"
        for t, name, val in meta.changed_params
        if name.startswith(_LOG_PARAM_PREFIXES)
    ]
    try:
        base = make_params(profile.name, from_log)
    except ParamError as exc:
        raise FwlandError(f"the log's parameters do not fit {profile.name}: {exc}") from exc
    params = base.with_values(dict(overrides)) if overrides else base
    return params, _origins(params, profile, from_log, overrides), tuple(notes)


def _origins(
    params: ParamSet,
    profile: Profile,
    from_log: Mapping[str, float],
    overrides: Mapping[str, float],
) -> tuple[ParamOrigin, ...]:
    log_names = {canonical_name(n, profile.name) for n in from_log}
    set_names = {canonical_name(n, profile.name) for n in overrides}
    rows = []
    for name in profile.params:
        if not name.startswith(_LOG_PARAM_PREFIXES):
            continue
        origin = "--set" if name in set_names else "log" if name in log_names else "default"
        rows.append(ParamOrigin(name, float(params[name]), origin))
    return tuple(rows)


# --------------------------------------------------------------------------- replay


def replay(
    path: str | Path,
    *,
    profile: str = "auto",
    assignments: Sequence[str] = (),
    grid_specs: Sequence[str] = (),
    tolerance_s: float = DEFAULT_TOLERANCE_S,
    allow_truncated: bool = False,
) -> ReplayResult:
    """Replay the ULog at ``path``; see the module docstring.

    ``assignments`` are ``NAME=VALUE`` overrides (``--set``), ``grid_specs`` what-if axes
    (``--grid NAME=START:STOP:STEP`` or ``NAME=V1,V2``) around the replay's parameters.
    """
    if not tolerance_s > 0:
        raise FwlandError(f"--tolerance must be > 0 s, got {tolerance_s!r}")
    log = ulog.read_ulog(path, allow_truncated=allow_truncated)
    prof, reason = choose_profile(log.meta, profile)
    auto, auto_reason = choose_profile(log.meta)
    mismatch = (
        () if auto.name == prof.name else (f"the log looks like {auto.name} ({auto_reason})",)
    )
    overrides = parse_assignments(list(assignments), prof.name)
    params, origins, pnotes = log_params(log.meta, prof, overrides)
    inputs = ulog.resample(
        log.topics, prof.rate_hz, physical_airspeed_only=prof.name not in _NO_SOURCE_CHECK
    )
    out = run_reference(inputs, params)
    trs = ulog.transitions_from_series(out.t_s, out.landed, "fwland")
    logged = logged_landed_at(log.reference, inputs.t_s)
    matches = compare(log.reference, trs, tolerance_s, t0_s=float(inputs.t_s[0]))
    matches = tuple(_with_cause(m, inputs, out, params, prof, log.topics) for m in matches)
    grid = parse_grid(list(grid_specs), prof.name) if grid_specs else {}
    rows: tuple[dict[str, Any], ...] = ()
    if grid:
        points = grid_points(params, grid)
        gout = run_grid(inputs, points)

        def cause(i: int, point: ParamSet) -> str:  # filters before the first takeoff are shared
            return "+".join(k for k, c in exceeded(out, inputs, point, prof).items() if c[i])

        rows = grid_rows(gout, grid, logged, log.reference, tolerance_s, cause)
    notes = (*log.meta.notes, *mismatch, *pnotes, *_launch_notes(log, prof, params))
    return ReplayResult(
        log, prof, reason, params, origins, inputs, out, trs, matches, tolerance_s, logged,
        grid, rows, notes,
    )  # fmt: skip


def _launch_notes(log: ulog.LogData, prof: Profile, params: ParamSet) -> tuple[str, ...]:
    """Say how the launch clamp (SPEC 2.2 step 2) was reconstructed, when it matters."""
    if not prof.launch_clamp or not params.get("FW_LAUN_DETCN_ON", 0.0):
        return ()
    if log.topics.launch is not None:
        return (f"launch_waiting from {log.topics.launch.source}",)
    return (
        "FW_LAUN_DETCN_ON = 1 but launch_detection_status is not logged: launch_waiting = 0, "
        "the launch clamp is not reconstructed",
    )


def logged_landed_at(ref: ulog.LogReference, t_s: npt.NDArray[np.float64]) -> Any:
    """The logged landed state (1.0 / 0.0) held at ``t_s``; nan where the log says nothing."""
    if ref.initial_landed is None:
        return np.full(t_s.shape, np.nan)
    idx, _age = ulog.hold(t_s, ref.t_s)
    held = np.where(idx >= 0, ref.landed[np.clip(idx, 0, None)], float(ref.initial_landed))
    return held.astype(np.float64)


def compare(
    ref: ulog.LogReference,
    reconstructed: Sequence[ulog.Transition],
    tolerance_s: float,
    *,
    t0_s: float = 0.0,
) -> tuple[Match, ...]:
    """Match logged and reconstructed transitions of the same kind, nearest first.

    A pair counts as reproduced (``ok``) when ``|replay - logged| <= tolerance_s``; pairs up to
    :data:`PAIR_WINDOW_S` apart are still shown side by side (not ok). A logged transition with
    no partner is "missed"; a reconstructed one left over is "extra". If the log starts flying,
    the detector's boot takeoff (within :data:`BOOT_WINDOW_S` of ``t0_s``) is shown, not
    counted.
    """
    free = list(reconstructed)
    rows: list[Match] = []
    if ref.initial_landed is False:
        boot = [tr for tr in free if tr.kind == "takeoff" and tr.t_s <= t0_s + BOOT_WINDOW_S][:1]
        for tr in boot:
            free.remove(tr)
            rows.append(Match("takeoff", None, tr.t_s, True, "boot: the log starts flying"))
    for lg in ref.transitions:
        cands = [tr for tr in free if tr.kind == lg.kind]
        best = min(cands, key=lambda tr: abs(tr.t_s - lg.t_s), default=None)
        if best is None or abs(best.t_s - lg.t_s) > max(PAIR_WINDOW_S, tolerance_s):
            rows.append(Match(lg.kind, lg.t_s, None, False, "missed"))
            continue
        free.remove(best)
        ok = abs(best.t_s - lg.t_s) <= tolerance_s
        rows.append(Match(lg.kind, lg.t_s, best.t_s, ok, "" if ok else "outside tolerance"))
    rows += [Match(tr.kind, None, tr.t_s, False, "extra") for tr in free]
    return tuple(sorted(rows, key=_match_time))


def _match_time(m: Match) -> float:
    t = m.replay_s if m.replay_s is not None else m.logged_s
    return t if t is not None else math.nan


# --------------------------------------------------------------------------- causes


def exceeded(out: Any, inputs: DetectorInputs, params: ParamSet, prof: Profile) -> dict[str, Any]:
    """Per filter, the (n,) bool array "this condition keeps raw landed false" (SPEC 2.2 5-6)."""
    as_invalid = ~inputs.airspeed_valid if prof.airspeed_validity else np.zeros(inputs.n, bool)
    vxy_thr = params["LNDFW_VEL_XY_MAX"] * np.where(
        as_invalid, prof.invalid_airspeed_vxy_factor, 1.0
    )
    conds = {
        "F_as": out.f_airspeed_m_s >= params["LNDFW_AIRSPD_MAX"],
        "F_xy": out.f_vxy_m_s >= vxy_thr,
        "F_z": out.f_vz_m_s >= params["LNDFW_VEL_Z_MAX"],
        "F_acc": ~(out.f_accel_m_s2 < params[prof.accel_param]),
    }
    if prof.rotation_check:
        both = as_invalid & ~inputs.v_xy_valid
        conds["F_rot"] = both & (out.f_rot_rad_s >= math.radians(params["LNDFW_ROT_MAX"]))
    return conds


_FEEDS = {"F_as": "airspeed", "F_xy": "lpos", "F_z": "lpos", "F_acc": "accel", "F_rot": "gyro"}


def _with_cause(
    m: Match, inputs: DetectorInputs, out: Any, params: ParamSet, prof: Profile,
    topics: ulog.LogTopics,
) -> Match:  # fmt: skip
    """Name the filter that caused a reconstructed transition, and its input's logged rate."""
    if m.replay_s is None:
        return m
    i = int(np.searchsorted(out.t_s, m.replay_s))
    conds = exceeded(out, inputs, params, prof)
    if m.kind == "landing":  # the streak of raw-true cycles began when the last filter cleared
        raw = np.asarray(out.landed_raw, bool)
        j = i - 1
        while j > 0 and raw[j]:
            j -= 1
        i = j
    names = [k for k, c in conds.items() if c[i]]
    if not names:
        names = ["not armed" if not inputs.armed[i] else "position timeout"]
    parts = []
    for k in names:
        tp = getattr(topics, _FEEDS.get(k, ""), None)
        parts.append(f"{k} ({tp.source} at {tp.rate_hz:.0f} Hz)" if tp is not None else k)
    cause = ", ".join(parts)
    return Match(m.kind, m.logged_s, m.replay_s, m.ok, f"{m.cause}; {cause}" if m.cause else cause)


# --------------------------------------------------------------------------- what-if grid


def grid_rows(
    gout: Any,
    grid: Mapping[str, Sequence[float]],
    logged: npt.NDArray[np.float64],
    ref: ulog.LogReference,
    tol_s: float = DEFAULT_TOLERANCE_S,
    cause: Callable[[int, ParamSet], str] | None = None,
) -> tuple[dict[str, Any], ...]:
    """One summary row per grid point (issue 7 item 3).

    Columns: the grid axes, ``takeoffs_s`` / ``landings_s`` (";"-joined times), ``first_takeoff_s``
    and its difference from the log's first takeoff, ``false_landed_n`` / ``false_landed_s`` /
    ``false_landed_intervals`` (see :func:`false_landed_intervals`), ``disarm_s`` (first
    auto-disarm) and ``disarm_in_air`` (a disarm while the log says flying). With ``cause``
    (cycle index, point -> text), ``takeoff_cause`` names the filter(s) that made the first
    takeoff: its input's logging rate bounds how well that time is known.
    """
    t = np.asarray(gout.t_s)
    logged_takeoffs = [tr.t_s for tr in ref.transitions if not tr.landed]
    names = list(grid)
    rows = []
    for p, point in enumerate(gout.points):
        landed = np.asarray(gout.landed[:, p], bool)
        trs = ulog.transitions_from_series(t, landed, "grid")
        takeoffs = [tr.t_s for tr in trs if not tr.landed]
        first = takeoffs[0] if takeoffs else math.nan
        false_iv = false_landed_intervals(t, landed, logged, ref, tol_s)
        disarm_idx = np.flatnonzero(np.asarray(gout.disarm[:, p], bool))
        row: dict[str, Any] = {n: float(point[n]) for n in names}
        row.update(
            takeoffs_s=";".join(f"{x:.3f}" for x in takeoffs),
            landings_s=";".join(f"{tr.t_s:.3f}" for tr in trs if tr.landed),
            first_takeoff_s=first,
            takeoff_cause=cause(int(np.searchsorted(t, first)), point)
            if cause and takeoffs
            else "",
            takeoff_diff_s=first - logged_takeoffs[0] if logged_takeoffs else math.nan,
            false_landed_n=len(false_iv),
            false_landed_s=float(sum(b - a for a, b in false_iv)),
            false_landed_intervals=";".join(f"{a:.3f}-{b:.3f}" for a, b in false_iv),
            disarm_s=float(t[disarm_idx[0]]) if disarm_idx.size else math.nan,
            disarm_in_air=int(bool(disarm_idx.size) and bool(np.any(logged[disarm_idx] == 0.0))),
        )
        rows.append(row)
    return tuple(rows)


def false_landed_intervals(
    t: npt.NDArray[np.float64],
    landed: BoolArray,
    logged: npt.NDArray[np.float64],
    ref: ulog.LogReference,
    tol_s: float,
) -> list[tuple[float, float]]:
    """[start, end) of each reconstructed landed period that *began* while the log says flying.

    A landed period carried over from the ground (a late takeoff) is a takeoff delay, not a
    false landing, and so is a landing within ``tol_s`` of a logged one.
    """
    edges = np.diff(np.concatenate([[0], landed.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    logged_landings = np.array([tr.t_s for tr in ref.transitions if tr.landed])
    out = []
    for a, b in zip(starts, ends, strict=True):
        if a == 0 or logged[a] != 0.0:
            continue
        if logged_landings.size and np.min(np.abs(logged_landings - t[a])) <= tol_s:
            continue
        out.append((float(t[a]), float(t[min(int(b), t.size - 1)])))
    return out


# --------------------------------------------------------------------------- report text


def format_report(res: ReplayResult) -> str:
    """The printed summary: log, profile, parameters, inputs, notes, transition comparison."""
    m, tp = res.log.meta, res.log.topics
    used = [t for t in (tp.lpos, tp.airspeed, tp.accel, tp.gyro, tp.armed) if t is not None]
    launch_on = bool(res.params.get("FW_LAUN_DETCN_ON", 0.0))
    shown = [p for p in res.param_origins if launch_on or not p.name.startswith("FW_LAUN_")]
    lines = [
        f"log:      {Path(m.path).name}: PX4 {m.version_text} on {m.hardware}, {m.vehicle_type}, "
        f"{m.duration_s:.1f} s",
        f"profile:  {res.profile.name} ({res.profile_reason}), {res.profile.rate_hz:g} Hz",
        "params:   " + ", ".join(f"{p.name}={p.value:g} ({p.origin})" for p in shown),
        "inputs:   "
        + ", ".join(f"{t.source} {t.rate_hz:.3g} Hz" for t in used)
        + f"; held at {res.profile.rate_hz:g} Hz, {res.inputs.n} cycles",
    ]
    lines += [f"note:     {n}" for n in res.notes]
    lines.append(
        f"transitions vs {res.log.reference.source} (tolerance {res.tolerance_s:g} s, "
        f"diff = replay - logged):"
    )
    lines.append(f"  {'event':<8} {'logged_s':>9} {'replay_s':>9} {'diff_s':>7}  result  cause")
    for mt in res.matches:
        lines.append(
            f"  {mt.kind:<8} {_num(mt.logged_s, 3):>9} {_num(mt.replay_s, 3):>9} "
            f"{_num(mt.diff_s, 3, signed=True):>7}  {'ok' if mt.ok else 'DIFF':<6}  {mt.cause}"
        )
    if not res.matches:
        lines.append("  (no transitions logged or reconstructed)")
    lines.append(_disarm_line(res))
    if res.grid_rows:
        lines.append(_grid_line(res.grid_rows))
    n_ok = sum(1 for mt in res.matches if mt.ok and mt.logged_s is not None)
    n_log = len(res.log.reference.transitions)
    n_extra = sum(1 for mt in res.matches if mt.cause.startswith("extra"))
    verdict = "agrees" if res.agrees else "differs"
    lines.append(
        f"result:   {verdict}: {n_ok}/{n_log} logged transitions reproduced within "
        f"{res.tolerance_s:g} s, {n_extra} extra"
    )
    return "\n".join(lines)


def _disarm_line(res: ReplayResult) -> str:
    t = res.output.t_s
    fired = [float(t[i]) for i in np.flatnonzero(np.asarray(res.output.disarm, bool))]
    logged = [ts for ts, armed in res.log.reference.armed_transitions if not armed]

    def fmt(xs: Sequence[float]) -> str:
        return ", ".join(f"{x:.3f} s" for x in xs) or "none"

    return f"disarm:   replay auto-disarm {fmt(fired)}; logged disarm {fmt(logged)}"


def _grid_line(rows: Sequence[Mapping[str, Any]]) -> str:
    firsts = [r["first_takeoff_s"] for r in rows if math.isfinite(r["first_takeoff_s"])]
    span = f"{min(firsts):.3f}-{max(firsts):.3f} s" if firsts else "none"
    n_false = sum(1 for r in rows if r["false_landed_n"])
    n_air = sum(1 for r in rows if r["disarm_in_air"])
    return (
        f"what-if:  {len(rows)} grid points (grid.csv): first takeoff {span}, {n_false} with "
        f"false landings in flight, {n_air} with an in-air disarm"
    )


def _num(x: float | None, digits: int, signed: bool = False) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    return f"{x:+.{digits}f}" if signed else f"{x:.{digits}f}"


# --------------------------------------------------------------------------- files


def write_outputs(res: ReplayResult, out_dir: str | Path, *, plot: bool = True) -> list[Path]:
    """Write detector_inputs.csv, replay.params (the replay's parameters, QGC format),
    replay.csv, replay.json, grid.csv (with a grid) and replay.png (``plot``) into ``out_dir``,
    each atomically. Returns the paths written. ``fwland detect detector_inputs.csv --profile P
    --params replay.params`` reproduces the replay's landed output."""
    from fwland.io import atomic, cyclecsv

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FwlandError(f"cannot create output directory {out}: {exc.strerror}") from exc
    names = ("detector_inputs.csv", "replay.params", "replay.csv", "replay.json")
    paths = [out / n for n in names]
    cyclecsv.write_inputs_csv(paths[0], res.inputs)  # atomic itself
    values = {p.name: p.value for p in res.param_origins}
    write_params_file(paths[1], values, profile=res.profile.name)  # atomic itself
    atomic.atomic_write_text(paths[2], _csv_text_columns(replay_columns(res)))
    atomic.atomic_write_text(paths[3], json_text(res))
    if res.grid_rows:
        paths.append(out / "grid.csv")
        atomic.atomic_write_text(paths[-1], _csv_text_rows(list(res.grid_rows)))
    if plot:
        paths.append(out / "replay.png")
        with atomic.atomic_open(paths[-1], "wb") as fh:
            plot_replay(res, fh)
    return paths


_OUTPUT_COLUMNS = ("f_vxy_m_s", "f_vz_m_s", "f_airspeed_m_s", "f_accel_m_s2", "f_rot_rad_s",
                   "landed_raw", "landed", "disarm")  # fmt: skip


def replay_columns(res: ReplayResult) -> dict[str, Any]:
    """replay.csv columns: the inputs, filter states, landed, disarm, effective armed and the
    logged landed state (nan where the log has none), one row per cycle."""
    cols: dict[str, Any] = dict(res.inputs.columns())
    cols.update({k: np.asarray(getattr(res.output, k)) for k in _OUTPUT_COLUMNS})
    cols["armed_effective"] = np.asarray(res.output.armed)
    cols["logged_landed"] = res.logged_landed
    return cols


def _fmt_column(name: str, arr: Any) -> list[str]:
    a = np.asarray(arr)
    if a.dtype == np.bool_:
        return ["1" if x else "0" for x in a.tolist()]
    spec = ".6f" if name == "t_s" else ".7g"
    return ["nan" if not math.isfinite(x) else format(x, spec) for x in a.astype(float).tolist()]


def _csv_text_columns(cols: Mapping[str, Any]) -> str:
    """Column arrays -> CSV text (fixed float format: the same log gives the same bytes)."""
    formatted = [_fmt_column(k, v) for k, v in cols.items()]
    lines = [",".join(cols), *(",".join(row) for row in zip(*formatted, strict=True))]
    return "\n".join(lines) + "\n"


def _csv_text_rows(rows: Sequence[Mapping[str, Any]]) -> str:
    def cell(name: str, v: Any) -> str:
        if isinstance(v, float):
            spec = ".6f" if name.endswith("_s") else ".6g"  # times to the microsecond
            return "nan" if not math.isfinite(v) else format(v, spec)
        return str(v)

    lines = [",".join(rows[0])] + [",".join(cell(k, v) for k, v in r.items()) for r in rows]
    return "\n".join(lines) + "\n"


def json_text(res: ReplayResult) -> str:
    """replay.json: profile, parameters and their origins, notes and the comparison."""
    import json

    m = res.log.meta
    doc = {
        "log": m.path,
        "px4_version": m.version_text,
        "hardware": m.hardware,
        "profile": res.profile.name,
        "profile_reason": res.profile_reason,
        "rate_hz": res.profile.rate_hz,
        "params": {p.name: {"value": p.value, "origin": p.origin} for p in res.param_origins},
        "reference": res.log.reference.source,
        "tolerance_s": res.tolerance_s,
        "agrees": res.agrees,
        "transitions": [
            {
                "kind": x.kind,
                "logged_s": x.logged_s,
                "replay_s": x.replay_s,
                "diff_s": x.diff_s,
                "ok": x.ok,
                "cause": x.cause,
            }
            for x in res.matches
        ],
        "topic_rates_hz": {k: round(v, 3) for k, v in sorted(m.topic_rates_hz.items())},
        "notes": list(res.notes),
    }
    return json.dumps(doc, indent=2) + "\n"


def plot_replay(res: ReplayResult, fh: Any) -> None:
    """replay.png: each filtered signal against its threshold, logged vs replayed landed, and
    the transitions, into the binary file object ``fh`` (matplotlib Agg, imported lazily)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ModuleNotFoundError as exc:
        raise FwlandError(
            'replay.png needs matplotlib: pip install "fwland[plot]" (or pass --no-plot)'
        ) from exc
    out, prof = res.output, res.profile
    t = np.asarray(out.t_s)
    panels = _panels(res)
    fig, axes = plt.subplots(len(panels) + 1, 1, sharex=True, figsize=(10, 2 * len(panels) + 2))
    for ax, (label, y, thr, pname, raw) in zip(axes, panels, strict=False):
        ax.plot(t, raw, lw=0.6, color="0.7", label="held input")
        ax.plot(t, y, lw=1, label=label.split()[0])
        ax.axhline(thr, color="r", ls="--", lw=1, label=f"{pname} {thr:g}")
        ax.set_ylabel(label)
        ax.legend(loc="upper left", fontsize=7)
    ax = axes[-1]
    ax.step(t, res.logged_landed + 0.04, where="post", label="logged landed", color="k")
    ax.step(t, np.asarray(out.landed, float), where="post", label="replay landed", color="C1")
    ax.step(t, np.asarray(out.armed, float) * 0.5, where="post", label="armed (x0.5)", color="g")
    ax.set_ylabel("state")
    ax.set_xlabel(f"time since log start [s] ({prof.name}, {prof.rate_hz:g} Hz)")
    ax.legend(loc="center left", fontsize=7)
    for mt in res.matches:
        for x, ls in ((mt.logged_s, ":"), (mt.replay_s, "-")):
            if x is not None:
                for a in axes:
                    a.axvline(x, color="0.4", ls=ls, lw=0.8)
    name = Path(res.log.meta.path).name
    axes[0].set_title(f"{name}: replay vs log (dotted: logged, solid: replay transitions)")
    fig.tight_layout()
    fig.savefig(fh, format="png", dpi=90)
    plt.close(fig)


def _panels(res: ReplayResult) -> list[tuple[str, Any, float, str, Any]]:
    """(label, filtered, threshold, parameter, held input) per filter panel."""
    out, ps, prof, inp = res.output, res.params, res.profile, res.inputs
    vxy = np.hypot(inp.vx_m_s, inp.vy_m_s)
    axy = np.hypot(inp.ax_m_s2, inp.ay_m_s2)
    panels = [
        ("F_as [m/s]", out.f_airspeed_m_s, ps["LNDFW_AIRSPD_MAX"], "LNDFW_AIRSPD_MAX",
         inp.airspeed_m_s),
        ("F_xy [m/s]", out.f_vxy_m_s, ps["LNDFW_VEL_XY_MAX"], "LNDFW_VEL_XY_MAX", vxy),
        ("F_z [m/s]", out.f_vz_m_s, ps["LNDFW_VEL_Z_MAX"], "LNDFW_VEL_Z_MAX", np.abs(inp.vz_m_s)),
        ("F_acc [m/s²]", out.f_accel_m_s2, ps[prof.accel_param], prof.accel_param, axy),
    ]  # fmt: skip
    if prof.rotation_check:
        thr = math.radians(ps["LNDFW_ROT_MAX"])
        rot = np.sqrt(inp.wx_rad_s**2 + inp.wy_rad_s**2 + inp.wz_rad_s**2)
        panels.append(("F_rot [rad/s]", out.f_rot_rad_s, thr, "LNDFW_ROT_MAX", rot))
    return panels
