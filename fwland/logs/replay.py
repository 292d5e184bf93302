"""Replay a PX4 log through fwland's land detector and compare with what PX4 logged (SPEC 10).

Orchestration only: :mod:`fwland.logs.ulog` reads the log, :mod:`fwland.logs.topics` resamples
it, :mod:`fwland.detector` computes. Steps: pick the profile from the log
(:func:`choose_profile`), take the log's own LNDFW_* / COM_DISARM_* values unless overridden
(:func:`log_params`), step the detector at the profile's rate, match reconstructed transitions
with the logged ones within a stated tolerance, and, for a what-if grid, summarise every grid
point (both :mod:`fwland.logs.replay_compare`). The printed comparison and the files are
:mod:`fwland.logs.replay_files`.

Why a tolerance and not equality: the log holds local position at ~10 Hz and airspeed at
~1 Hz while the detector ran at ~100 Hz on unlogged samples, so the reconstructed filters see
each input up to one logging interval late (and the cycle phase is unknown to one cycle).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.arrays import hold_index
from fwland.core.errors import FwlandError, ParamError
from fwland.core.grid import grid_points, validate_grid
from fwland.core.params import ParamSet, canonical_name, make_params
from fwland.core.profiles import DEFAULT_PROFILE, Profile, get_profile
from fwland.detector.fast import run_grid
from fwland.detector.inputs import DetectorInputs
from fwland.detector.reference import run_reference
from fwland.logs import topics, ulog
from fwland.logs.replay_compare import (
    DEFAULT_TOLERANCE_S,
    Match,
    compare,
    exceeded,
    grid_rows,
    with_cause,
)

#: Profiles whose firmware counted only a physical airspeed sensor as valid (SPEC 2.2). PX4 up to
#: v1.13 filtered whatever airspeed_validated published; unknown (newer) profiles check.
_NO_SOURCE_CHECK = ("px4-1.8", "px4-1.11")
#: Parameter families the replay takes from the log (issue 7; FW_LAUN_* for the launch clamp).
_LOG_PARAM_PREFIXES = ("LNDFW_", "COM_DISARM_", "FW_LAUN_")


@dataclass(frozen=True)
class ParamOrigin:
    """One detector parameter of the replay: its value and where it came from."""

    name: str
    value: float
    origin: str  # "log", "--set" or "default" (the profile's)


@dataclass(frozen=True)
class ReplayResult:
    """Everything one replay produced (see :func:`replay`)."""

    log: topics.LogData
    profile: Profile
    profile_reason: str
    params: ParamSet
    param_origins: tuple[ParamOrigin, ...]
    inputs: DetectorInputs
    output: Any  # fwland.detector.model.DetectorOutput
    transitions: tuple[topics.Transition, ...]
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


def choose_profile(meta: topics.LogMeta, requested: str = "auto") -> tuple[Profile, str]:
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
    meta: topics.LogMeta, profile: Profile, overrides: Mapping[str, float]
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
    replaced = {canonical_name(n, profile.name) for n in overrides}
    kept = {k: v for k, v in from_log.items() if canonical_name(k, profile.name) not in replaced}
    try:  # a --set value replaces the log's before it is checked (an absurd one included)
        base = make_params(profile.name, kept)
    except ParamError as exc:
        raise FwlandError(
            f"the log's parameters do not fit {profile.name}: {exc}; or replace the log's "
            "value with --set NAME=VALUE"
        ) from exc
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
    overrides: Mapping[str, float] | None = None,
    grid: Mapping[str, Sequence[float]] | None = None,
    tolerance_s: float = DEFAULT_TOLERANCE_S,
    allow_truncated: bool = False,
) -> ReplayResult:
    """Replay the ULog at ``path``; see the module docstring.

    ``overrides``: parameter name -> value, replacing the log's (``--set``); ``grid``: name ->
    values, what-if axes around the replay's parameters (``--grid``). Both are checked against
    the chosen profile (names, ranges) before the log is resampled.
    """
    if not tolerance_s > 0:
        raise FwlandError(f"--tolerance must be > 0 s, got {tolerance_s!r}")
    log = ulog.read_ulog(path, allow_truncated=allow_truncated)
    prof, reason = choose_profile(log.meta, profile)
    auto, auto_reason = choose_profile(log.meta)
    mismatch = (
        () if auto.name == prof.name else (f"the log looks like {auto.name} ({auto_reason})",)
    )
    params, origins, pnotes = log_params(log.meta, prof, dict(overrides or {}))
    axes = validate_grid(grid, prof.name) if grid else {}
    inputs = topics.resample(
        log.topics, prof.rate_hz, physical_airspeed_only=prof.name not in _NO_SOURCE_CHECK
    )
    out = run_reference(inputs, params)
    trs = topics.transitions_from_series(out.t_s, out.landed, "fwland")
    logged = logged_landed_at(log.reference, inputs.t_s)
    matches = compare(log.reference, trs, tolerance_s, t0_s=float(inputs.t_s[0]))
    matches = tuple(with_cause(m, inputs, out, params, prof, log.topics) for m in matches)
    rows: tuple[dict[str, Any], ...] = ()
    if axes:
        points = grid_points(params, axes)
        gout = run_grid(inputs, points)

        def cause(i: int, point: ParamSet) -> str:  # filters before the first takeoff are shared
            return "+".join(k for k, c in exceeded(out, inputs, point, prof).items() if c[i])

        rows = grid_rows(gout, axes, logged, log.reference, tolerance_s, cause)
    notes = (*log.meta.notes, *mismatch, *pnotes, *_launch_notes(log, prof, params))
    return ReplayResult(
        log, prof, reason, params, origins, inputs, out, trs, matches, tolerance_s, logged,
        axes, rows, notes,
    )  # fmt: skip


def _launch_notes(log: topics.LogData, prof: Profile, params: ParamSet) -> tuple[str, ...]:
    """Say how the launch clamp (SPEC 2.2 step 2) was reconstructed, when it matters."""
    if not prof.launch_clamp or not params.get("FW_LAUN_DETCN_ON", 0.0):
        return ()
    if log.topics.launch is not None:
        return (f"launch_waiting from {log.topics.launch.source}",)
    return (
        "FW_LAUN_DETCN_ON = 1 but launch_detection_status is not logged: launch_waiting = 0, "
        "the launch clamp is not reconstructed",
    )


def logged_landed_at(ref: topics.LogReference, t_s: npt.NDArray[np.float64]) -> Any:
    """The logged landed state (1.0 / 0.0) held at ``t_s``; nan where the log says nothing."""
    if ref.initial_landed is None:
        return np.full(t_s.shape, np.nan)
    idx = hold_index(ref.t_s, t_s)
    held = np.where(idx >= 0, ref.landed[np.clip(idx, 0, None)], float(ref.initial_landed))
    return held.astype(np.float64)
