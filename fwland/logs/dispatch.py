"""``fwland replay``'s entry point: one log in, the replay of the detector PX4 ran on it out.

:func:`replay_log` parses the log once, reads which vehicle flew it
(:func:`fwland.logs.vehicle.classify`) and replays it with the detector PX4 runs on that
vehicle: fixed wings with the fixed-wing detector (:func:`fwland.logs.replay.replay`),
multicopters and VTOLs with the multicopter one (:func:`fwland.logs.mc_replay.replay_mc`; a
VTOL never with the fixed-wing one). It is a function of the log path and the options only, so
a many-logs runner can call it per log in worker processes; :func:`log_vehicle` gives the
vehicle of a log without replaying it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from fwland.core.errors import FwlandError, InputFileError
from fwland.core.profiles import PROFILES
from fwland.core.profiles_mc import MC_PROFILES
from fwland.logs import ulog
from fwland.logs.mc_replay import McReplayResult, replay_mc
from fwland.logs.replay import ReplayResult, replay
from fwland.logs.replay_compare import DEFAULT_TOLERANCE_S
from fwland.logs.vehicle import VehicleKind, classify

#: ``--vehicle`` choices.
VEHICLES = ("auto", "fixed-wing", "multicopter")

AnyReplay = ReplayResult | McReplayResult


def log_vehicle(path: str | Path, *, allow_truncated: bool = False) -> VehicleKind:
    """The vehicle of the log at ``path`` and the evidence (parses the whole log)."""
    raw = ulog.read_raw(path, allow_truncated=allow_truncated)
    return classify(raw.tables, raw.params, sitl=raw.sitl)


def _profile_kind(profile: str) -> str | None:
    """The detector a ``--profile`` belongs to (None for "auto" or an unknown name)."""
    if profile in MC_PROFILES:
        return "multicopter"
    return "fixed-wing" if profile in PROFILES else None


def detector_for(kind: VehicleKind, vehicle: str, profile: str) -> str:
    """Which detector replays a log: PX4's for its vehicle; ``vehicle`` (``--vehicle``) or a
    multicopter ``--profile`` decide only when the log does not say; a contradiction is an
    error."""
    if vehicle not in VEHICLES:
        raise FwlandError(f"unknown --vehicle {vehicle!r}; choose one of {', '.join(VEHICLES)}")
    wanted = vehicle if vehicle != "auto" else _profile_kind(profile)
    own = kind.detector
    if own is None and kind.kind != "unknown":
        raise InputFileError(
            f"this log is from a {kind} vehicle; PX4 runs neither land detector fwland "
            "replays (fixed-wing, multicopter) on it"
        )
    if own is None:
        return wanted or "fixed-wing"
    if wanted is not None and wanted != own:
        raise FwlandError(
            f"this log is from a {kind}: PX4 runs the {own} land detector on it, not the "
            f"{wanted} one (--vehicle / --profile)"
        )
    return own


def replay_log(
    path: str | Path,
    *,
    vehicle: str = "auto",
    profile: str = "auto",
    overrides: Mapping[str, float] | None = None,
    grid: Mapping[str, Sequence[float]] | None = None,
    tolerance_s: float = DEFAULT_TOLERANCE_S,
    allow_truncated: bool = False,
    raw: ulog.RawLog | None = None,
) -> AnyReplay:
    """Replay the log at ``path`` with the detector PX4 ran on its vehicle (module docstring).

    Options as :func:`fwland.logs.replay.replay`; ``vehicle`` is ``--vehicle`` (used only when
    the log does not say which vehicle flew it); ``raw``: the log already parsed.
    """
    if raw is None:
        raw = ulog.read_raw(path, allow_truncated=allow_truncated)
    kind = classify(raw.tables, raw.params, sitl=raw.sitl)
    if detector_for(kind, vehicle, profile) == "multicopter":
        if kind.kind == "unknown":
            kind = VehicleKind("multicopter", f"--vehicle multicopter ({kind.evidence})")
        return replay_mc(
            raw, kind, profile=profile, overrides=overrides, grid=grid, tolerance_s=tolerance_s
        )
    return replay(
        path,
        profile=profile,
        overrides=overrides,
        grid=grid,
        tolerance_s=tolerance_s,
        allow_truncated=allow_truncated,
        raw=raw,
    )
