"""PX4 ULog -> detector-cycle inputs (SPEC 10). The only module that imports pyulog.

pyulog is an optional extra (``pip install "fwland[ulog]"``) and is imported lazily, so the rest of
fwland works without it. Two halves:

- :func:`read_ulog` reads a log into plain arrays (:class:`LogTopics`, one :class:`Topic` per
  detector input, with canonical field names), the logged reference transitions
  (``vehicle_land_detected.landed``, else the commander's "Takeoff detected" / "Landing detected"
  messages) and :class:`LogMeta` (firmware version, parameters, vehicle type, rates, notes).
- :func:`resample` is pure numpy: it steps a cycle clock at the firmware's detector rate and
  holds each topic's last logged value (never run the filters at the logged rate, SPEC 10).
  Tests build :class:`Topic` arrays directly, without a log file.

Limits of a replay (deliberate, documented, tested):

- The cycle clock is a regular grid at the profile rate, phase-anchored at the first logged
  local-position sample. The firmware ran once per local-position publication, whose times are
  only partly logged (10 Hz of ~100 Hz), so cycle phase is known to about one cycle.
- Sub-sampled topics are held: an input reaches the filters up to one logging interval late.
- Staleness: the logger writes at most one sample per logging interval, so a logged gap up to
  that interval says nothing about the topic's real age. The age used for timeouts is therefore
  ``max(0, t - t_last_logged - interval)`` with ``interval`` the topic's median logged spacing:
  the smallest age consistent with the log. A topic that really stopped trips its timeout at most
  one logging interval late.
- Acceleration falls back to ``sensor_combined`` (raw, unfiltered) when ``vehicle_acceleration``
  is not logged; gyro likewise. Each fallback is recorded in ``LogMeta.notes``.
"""

from __future__ import annotations

import contextlib
import importlib
import io
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.errors import FwlandError, InputFileError
from fwland.detector.inputs import DetectorInputs
from fwland.logs import ulog_scan

FloatArray = npt.NDArray[np.float64]

#: SPEC 2.2: airspeed older than 1 s is invalid (PX4 FixedwingLandDetector).
AIRSPEED_TIMEOUT_S = 1.0
#: airspeed_validated source / selected index values of a physical sensor (PX4 airspeed_validated
#: msg: -1 disabled, 0 ground-minus-wind, 1..3 sensors, 4 synthetic).
PHYSICAL_AIRSPEED_SOURCES = (1, 2, 3)
#: vehicle_status.arming_state value for "armed" (PX4 vehicle_status msg, all releases).
ARMING_STATE_ARMED = 2
#: launch_detection_status.launch_detection_state "waiting for launch" (PX4 msg, v1.14+).
LAUNCH_WAITING = 0
#: vehicle_status.vehicle_type (PX4 msg): 1 rotary wing, 2 fixed wing, 3 rover, 4 airship.
VEHICLE_TYPES = {0: "unknown", 1: "rotary wing", 2: "fixed wing", 3: "rover", 4: "airship"}
#: MAV_TYPE parameter values (MAVLink MAV_TYPE) of fixed-wing airframes.
MAV_TYPE_FIXED_WING = 1
#: ver_sw_release low byte: 255 release, 192+ RC, 128+ beta, 64+ alpha, 0 development.
RELEASE_TYPES = ((255, ""), (192, "rc"), (128, "beta"), (64, "alpha"), (0, "dev"))


@dataclass(frozen=True)
class Topic:
    """One logged topic as plain arrays: sample times and canonical fields of the same length.

    ``t_s``: (k,) seconds since log start, sorted. ``values``: field name -> (k,) float array.
    ``source`` names where it came from (e.g. ``"sensor_combined.accelerometer_m_s2"``).
    """

    source: str
    t_s: FloatArray
    values: Mapping[str, FloatArray]

    def __post_init__(self) -> None:
        t = np.asarray(self.t_s, dtype=np.float64)
        if t.ndim != 1 or t.size == 0:
            raise ValueError(f"Topic {self.source}: t_s must be a non-empty 1-D array")
        order = np.argsort(t, kind="stable")
        object.__setattr__(self, "t_s", t[order])
        vals = {}
        for name, arr in self.values.items():
            a = np.asarray(arr, dtype=np.float64)
            if a.shape != t.shape:
                raise ValueError(
                    f"Topic {self.source}.{name} has shape {a.shape}, t_s has shape {t.shape}"
                )
            vals[name] = a[order]
        object.__setattr__(self, "values", vals)

    @property
    def interval_s(self) -> float:
        """Median logged sample spacing in s (0 for a single sample)."""
        return float(np.median(np.diff(self.t_s))) if self.t_s.size > 1 else 0.0

    @property
    def rate_hz(self) -> float:
        """Mean logged rate in Hz (0 for a single sample)."""
        span = float(self.t_s[-1] - self.t_s[0])
        return (self.t_s.size - 1) / span if span > 0 else 0.0


@dataclass(frozen=True)
class LogTopics:
    """The detector's inputs as logged, with canonical fields.

    lpos: vx, vy, vz [m/s NED], v_xy_valid [0/1]. airspeed: tas [m/s], physical [0/1] (or None:
    no airspeed logged). accel: x, y, z [m/s^2 FRD]. gyro: x, y, z [rad/s]. armed: armed [0/1]
    (or None: assume armed throughout). launch: waiting [0/1] from launch_detection_status (or
    None: launch_waiting 0).
    """

    lpos: Topic
    accel: Topic
    gyro: Topic
    airspeed: Topic | None = None
    armed: Topic | None = None
    launch: Topic | None = None


@dataclass(frozen=True)
class Transition:
    """A landed-state change: at ``t_s`` (s since log start) landed became ``landed``."""

    t_s: float
    landed: bool
    source: str

    @property
    def kind(self) -> str:
        return "landing" if self.landed else "takeoff"


@dataclass(frozen=True)
class LogMeta:
    """What a log says about itself. Times in s since log start."""

    path: str
    px4_version: tuple[int, int, int] | None
    version_text: str
    hardware: str
    vehicle_type: str
    duration_s: float
    params: Mapping[str, float]
    changed_params: tuple[tuple[float, str, float], ...] = ()
    topic_rates_hz: Mapping[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class LogReference:
    """The log's own landed output: transitions, initial state and the landed series."""

    source: str
    initial_landed: bool | None
    transitions: tuple[Transition, ...]
    t_s: FloatArray
    landed: FloatArray
    armed_transitions: tuple[tuple[float, bool], ...] = ()


@dataclass(frozen=True)
class LogData:
    """Everything :func:`read_ulog` extracts from one log."""

    topics: LogTopics
    reference: LogReference
    meta: LogMeta


# --------------------------------------------------------------------------- resampling (pure)


def cycle_clock(topics: LogTopics, rate_hz: float) -> FloatArray:
    """Cycle times in s: a regular grid at ``rate_hz`` anchored at the first local position.

    Starts once local position, accel and gyro have all been logged (a NaN acceleration would
    poison F_acc for good, SPEC 2.2) and ends at the last logged sample of any of them.
    """
    if not rate_hz > 0:
        raise ValueError(f"rate_hz must be > 0, got {rate_hz!r}")
    required = (topics.lpos, topics.accel, topics.gyro)
    t_first = max(float(tp.t_s[0]) for tp in required)
    t_last = max(float(tp.t_s[-1]) for tp in required)
    anchor = float(topics.lpos.t_s[0])
    k0 = int(np.ceil((t_first - anchor) * rate_hz - 1e-9))
    k1 = int(np.floor((t_last - anchor) * rate_hz + 1e-9))
    if k1 < k0:
        raise InputFileError(
            f"the log has no time span where local position, acceleration and gyro were all "
            f"logged (starts {t_first:.3f} s, ends {t_last:.3f} s)"
        )
    return np.round(anchor + np.arange(k0, k1 + 1) / rate_hz, 6)


def hold(t_cycle_s: FloatArray, t_sample_s: FloatArray) -> tuple[npt.NDArray[np.intp], FloatArray]:
    """Zero-order hold: index of the last sample at or before each cycle, and its age in s.

    Returns ``(idx, age_s)``, both (n,). Before the first sample idx is -1 and age is inf.
    """
    idx = np.searchsorted(t_sample_s, t_cycle_s, side="right") - 1
    age = np.where(idx >= 0, t_cycle_s - t_sample_s[np.clip(idx, 0, None)], np.inf)
    return idx, age


def held(topic: Topic, t_cycle_s: FloatArray, fill: float = np.nan) -> dict[str, FloatArray]:
    """Each field of ``topic`` held at ``t_cycle_s`` (``fill`` before the first sample), plus
    ``age_s``: the smallest real age consistent with the logging interval (module docstring)."""
    idx, age = hold(t_cycle_s, topic.t_s)
    ok = idx >= 0
    out = {
        name: np.where(ok, arr[np.clip(idx, 0, None)], fill) for name, arr in topic.values.items()
    }
    out["age_s"] = np.maximum(age - topic.interval_s, 0.0)
    return out


def resample(
    topics: LogTopics,
    rate_hz: float,
    *,
    physical_airspeed_only: bool = True,
    airspeed_timeout_s: float = AIRSPEED_TIMEOUT_S,
) -> DetectorInputs:
    """Detector-cycle inputs at ``rate_hz``, each topic holding its last logged value.

    ``lpos_age_s`` is the held local position's age (see module docstring); the detector applies
    the profile's local-position timeout to it. ``airspeed_valid`` is finite, younger than
    ``airspeed_timeout_s`` and (if ``physical_airspeed_only``) from a physical sensor.
    """
    t = cycle_clock(topics, rate_hz)
    lp = held(topics.lpos, t)
    acc = held(topics.accel, t)
    gyr = held(topics.gyro, t)
    cols: dict[str, Any] = {
        "t_s": t,
        "vx_m_s": lp["vx"],
        "vy_m_s": lp["vy"],
        "vz_m_s": lp["vz"],
        "v_xy_valid": lp.get("v_xy_valid", np.ones_like(t)) > 0.5,
        "lpos_age_s": lp["age_s"],
        "ax_m_s2": acc["x"],
        "ay_m_s2": acc["y"],
        "az_m_s2": acc["z"],
        "wx_rad_s": gyr["x"],
        "wy_rad_s": gyr["y"],
        "wz_rad_s": gyr["z"],
    }
    cols.update(_airspeed_columns(topics.airspeed, t, physical_airspeed_only, airspeed_timeout_s))
    if topics.launch is not None:
        cols["launch_waiting"] = held(topics.launch, t, fill=0.0)["waiting"] > 0.5
    if topics.armed is None:
        cols["armed"] = np.ones(t.shape, dtype=bool)
    else:
        cols["armed"] = held(topics.armed, t, fill=0.0)["armed"] > 0.5
    return DetectorInputs.from_columns(cols)


def _airspeed_columns(
    topic: Topic | None, t: FloatArray, physical_only: bool, timeout_s: float
) -> dict[str, Any]:
    if topic is None:
        return {"airspeed_m_s": np.full(t.shape, np.nan), "airspeed_valid": np.zeros(t.shape, bool)}
    a = held(topic, t)
    valid = np.isfinite(a["tas"]) & (a["age_s"] <= timeout_s)
    if physical_only and "physical" in a:
        valid &= a["physical"] > 0.5
    return {"airspeed_m_s": a["tas"], "airspeed_valid": valid}


def transitions_from_series(
    t_s: FloatArray, landed: npt.ArrayLike, source: str
) -> tuple[Transition, ...]:
    """Landed-state changes of a 0/1 series sampled at ``t_s``, at the first changed sample."""
    lv = np.asarray(landed) > 0.5
    idx = np.flatnonzero(lv[1:] != lv[:-1]) + 1
    return tuple(Transition(float(t_s[i]), bool(lv[i]), source) for i in idx)


# --------------------------------------------------------------------------- reading (pyulog)


def _pyulog() -> Any:
    try:
        return importlib.import_module("pyulog")
    except ModuleNotFoundError as exc:
        raise FwlandError(
            'reading PX4 logs needs pyulog, an optional extra: pip install "fwland[ulog]"'
        ) from exc


def read_ulog(path: str | Path, *, allow_truncated: bool = False) -> LogData:
    """Read a PX4 ULog into topics, reference transitions and metadata.

    Raises :class:`InputFileError` for a missing, truncated or corrupt file (a truncated file is
    accepted with ``allow_truncated``: its readable part is used and a note says so), a vehicle
    that is not a fixed wing, or a log without local position / acceleration / gyro.
    """
    p = Path(path)
    if not p.is_file():
        raise InputFileError(f"{p}: no such log file")
    notes: list[str] = []
    ulog = _open(p, allow_truncated, notes)
    start_us = int(ulog.start_timestamp)
    tables = {(d.name, d.multi_id): d.data for d in ulog.data_list}
    _check_fixed_wing(p, tables, ulog.initial_parameters, notes)
    topics = _topics(p, tables, start_us, notes)
    reference = _reference(tables, ulog, start_us, topics, notes)
    meta = _meta(p, ulog, tables, start_us, notes)
    return LogData(topics=topics, reference=reference, meta=meta)


def _open(p: Path, allow_truncated: bool, notes: list[str]) -> Any:
    pyulog = _pyulog()
    scan = ulog_scan.scan_ulog(p)  # bounded; corrupt -> one-line InputFileError (issue 15)
    if scan.truncated_at is not None:
        end = scan.truncated_at
        msg = f"{p}: the ULog is truncated (the last message is cut off at byte {end})"
        if not any(t.count for t in scan.topics):
            raise InputFileError(f"{msg}, before any logged data: nothing to replay")
        if not allow_truncated:
            raise InputFileError(f"{msg}; pass --allow-truncated to replay its readable part")
        notes.append(f"{msg}; replayed the readable part")
    ulog_scan.check_replay_memory(scan)
    if scan.unknown_messages:
        notes.append(f"skipped {scan.unknown_messages} messages of unknown type")
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # pyulog prints its own warnings
            ulog = pyulog.ULog(str(p))
    except Exception as exc:  # pyulog raises bare exceptions on broken files
        why = " ".join(str(exc).split()) or type(exc).__name__
        raise InputFileError(f"{p}: cannot parse the ULog ({why}); the file is corrupt") from exc
    if getattr(ulog, "file_corruption", False):
        raise InputFileError(
            f"{p}: the ULog is corrupt (pyulog found invalid messages); re-download the log"
        )
    if not ulog.data_list:
        raise InputFileError(f"{p}: the ULog contains no logged data")
    return ulog


def _check_fixed_wing(
    p: Path, tables: Mapping[Any, Any], params: Mapping[str, Any], notes: list[str]
) -> None:
    kind = _vehicle_type(tables, params)
    if kind == "fixed wing":
        return
    if kind == "unknown":
        notes.append("vehicle type unknown (no vehicle_status, no MAV_TYPE): assumed fixed wing")
        return
    raise InputFileError(
        f"{p}: this log is from a {kind} vehicle; fwland replays only PX4's fixed-wing land "
        f"detector (SPEC 2), so a {kind} log cannot be checked against it"
    )


def _vehicle_type(tables: Mapping[Any, Any], params: Mapping[str, Any]) -> str:
    vs = tables.get(("vehicle_status", 0))
    if vs is not None:
        if "is_vtol" in vs and np.any(vs["is_vtol"]):
            return "VTOL"
        if "vehicle_type" in vs:
            types, counts = np.unique(vs["vehicle_type"], return_counts=True)
            return VEHICLE_TYPES.get(int(types[np.argmax(counts)]), "unknown")
        if "is_rotary_wing" in vs:
            return "rotary wing" if np.any(vs["is_rotary_wing"]) else "fixed wing"
    if "MAV_TYPE" in params:
        return "fixed wing" if int(params["MAV_TYPE"]) == MAV_TYPE_FIXED_WING else "non-fixed-wing"
    return "unknown"


def _t(data: Mapping[str, Any], start_us: int) -> FloatArray:
    return (np.asarray(data["timestamp"]).astype(np.int64) - start_us) / 1e6


def _vec(data: Mapping[str, Any], base: str) -> dict[str, FloatArray] | None:
    keys = [f"{base}[{i}]" for i in range(3)]
    if not all(k in data for k in keys):
        return None
    return {ax: np.asarray(data[k], dtype=np.float64) for ax, k in zip("xyz", keys, strict=True)}


def _imu_topic(
    p: Path,
    tables: Mapping[Any, Any],
    what: str,
    firmware: str,
    fallback: str,
    start_us: int,
    notes: list[str],
) -> Topic:
    """The firmware's own topic ``firmware.xyz`` if logged, else ``sensor_combined.fallback``."""
    for topic, base in ((firmware, "xyz"), ("sensor_combined", fallback)):
        data = tables.get((topic, 0))
        vec = None if data is None else _vec(data, base)
        if data is not None and vec is not None:
            if topic != firmware:
                notes.append(f"{firmware} not logged: {what} from {topic}.{base} (unfiltered)")
            return Topic(f"{topic}.{base}", _t(data, start_us), vec)
    raise InputFileError(
        f"{p}: no {what} in the log (neither {firmware} nor sensor_combined); the detector "
        f"needs it (SPEC 10)"
    )


def _topics(p: Path, tables: Mapping[Any, Any], start_us: int, notes: list[str]) -> LogTopics:
    lpos = _lpos(p, tables, start_us)
    accel = _imu_topic(
        p, tables, "acceleration", "vehicle_acceleration", "accelerometer_m_s2", start_us, notes
    )
    gyro = _imu_topic(p, tables, "gyro", "vehicle_angular_velocity", "gyro_rad", start_us, notes)
    airspeed = _airspeed(tables, start_us, notes)
    armed = _armed(tables, start_us, notes)
    launch = _launch(tables, start_us)
    return LogTopics(lpos, accel, gyro, airspeed=airspeed, armed=armed, launch=launch)


def _lpos(p: Path, tables: Mapping[Any, Any], start_us: int) -> Topic:
    data = tables.get(("vehicle_local_position", 0))
    if data is None or not all(k in data for k in ("vx", "vy", "vz")):
        raise InputFileError(
            f"{p}: no vehicle_local_position velocities in the log; the detector's velocity "
            f"filters and position timeout need them (SPEC 10), and nothing can replace them"
        )
    vals = {k: np.asarray(data[k], dtype=np.float64) for k in ("vx", "vy", "vz")}
    if "v_xy_valid" in data:
        vals["v_xy_valid"] = np.asarray(data["v_xy_valid"], dtype=np.float64)
    return Topic("vehicle_local_position", _t(data, start_us), vals)


def _airspeed(tables: Mapping[Any, Any], start_us: int, notes: list[str]) -> Topic | None:
    for name in ("airspeed_validated", "airspeed"):
        data = tables.get((name, 0))
        if data is None or "true_airspeed_m_s" not in data:
            continue
        vals = {"tas": np.asarray(data["true_airspeed_m_s"], dtype=np.float64)}
        for src in ("airspeed_source", "selected_airspeed_index"):
            if src in data:
                phys = np.isin(np.asarray(data[src]), PHYSICAL_AIRSPEED_SOURCES)
                vals["physical"] = phys.astype(np.float64)
                break
        if name != "airspeed_validated":
            notes.append("airspeed_validated not logged: airspeed from the raw airspeed topic")
        return Topic(f"{name}.true_airspeed_m_s", _t(data, start_us), vals)
    notes.append("no airspeed in the log: airspeed invalid every cycle (F_as reset to 0)")
    return None


def _launch(tables: Mapping[Any, Any], start_us: int) -> Topic | None:
    """Launch detector state (PX4 v1.14+ launch_detection_status; 0 = waiting for launch)."""
    data = tables.get(("launch_detection_status", 0))
    if data is None or "launch_detection_state" not in data:
        return None
    waiting = (np.asarray(data["launch_detection_state"]) == LAUNCH_WAITING).astype(np.float64)
    return Topic("launch_detection_status.launch_detection_state", _t(data, start_us),
                 {"waiting": waiting})  # fmt: skip


def _armed(tables: Mapping[Any, Any], start_us: int, notes: list[str]) -> Topic | None:
    data = tables.get(("actuator_armed", 0))
    if data is not None and "armed" in data:
        return Topic("actuator_armed.armed", _t(data, start_us), {"armed": data["armed"]})
    data = tables.get(("vehicle_status", 0))
    if data is not None and "arming_state" in data:
        notes.append("actuator_armed not logged: armed from vehicle_status.arming_state")
        armed = (np.asarray(data["arming_state"]) == ARMING_STATE_ARMED).astype(np.float64)
        return Topic("vehicle_status.arming_state", _t(data, start_us), {"armed": armed})
    notes.append("no actuator_armed or vehicle_status in the log: assumed armed throughout")
    return None


def _reference(
    tables: Mapping[Any, Any], ulog: Any, start_us: int, topics: LogTopics, notes: list[str]
) -> LogReference:
    armed_tr: tuple[tuple[float, bool], ...] = ()
    if topics.armed is not None:
        a = topics.armed
        armed_tr = tuple(
            (tr.t_s, tr.landed)
            for tr in transitions_from_series(a.t_s, a.values["armed"], a.source)
        )
    data = tables.get(("vehicle_land_detected", 0))
    if data is not None and "landed" in data:
        t, landed = _t(data, start_us), np.asarray(data["landed"], dtype=np.float64)
        trs = transitions_from_series(t, landed, "vehicle_land_detected")
        return LogReference(
            "vehicle_land_detected", bool(landed[0] > 0.5), trs, t, landed, armed_tr
        )
    trs = _commander_transitions(ulog, start_us)
    if trs:
        notes.append("vehicle_land_detected not logged: reference from commander messages")
        t = np.array([tr.t_s for tr in trs])
        landed = np.array([float(tr.landed) for tr in trs])
        return LogReference("commander messages", not trs[0].landed, trs, t, landed, armed_tr)
    notes.append("no vehicle_land_detected and no takeoff/landing messages: nothing to compare")
    return LogReference("none", None, (), np.empty(0), np.empty(0), armed_tr)


def _commander_transitions(ulog: Any, start_us: int) -> tuple[Transition, ...]:
    out = []
    for msg in ulog.logged_messages:
        text = str(msg.message)
        for phrase, landed in (("Takeoff detected", False), ("Landing detected", True)):
            if phrase in text:
                t_s = (int(msg.timestamp) - start_us) / 1e6
                out.append(Transition(t_s, landed, "commander message"))
    return tuple(out)


def _version(info: Mapping[str, Any]) -> tuple[tuple[int, int, int] | None, str]:
    raw = int(info.get("ver_sw_release", 0) or 0)
    major, minor, patch, kind = (
        (raw >> 24) & 0xFF,
        (raw >> 16) & 0xFF,
        (raw >> 8) & 0xFF,
        raw & 0xFF,
    )
    if raw == 0 or (major, minor) == (0, 0):
        return None, f"unknown (ver_sw {str(info.get('ver_sw', '?'))[:10]})"
    suffix = next(s for lo, s in RELEASE_TYPES if kind >= lo)
    return (major, minor, patch), f"v{major}.{minor}.{patch}" + (f"-{suffix}" if suffix else "")


def _meta(
    p: Path, ulog: Any, tables: Mapping[Any, Any], start_us: int, notes: list[str]
) -> LogMeta:
    info = dict(ulog.msg_info_dict)
    version, text = _version(info)
    params = {str(k): float(v) for k, v in ulog.initial_parameters.items()}
    changed = tuple(
        ((int(ts) - start_us) / 1e6, str(name), float(val))
        for ts, name, val in ulog.changed_parameters
        if int(ts) > start_us
    )
    rates = {
        name: Topic(name, _t(d, start_us), {}).rate_hz
        for (name, mid), d in tables.items()
        if mid == 0 and len(d["timestamp"]) > 0
    }
    return LogMeta(
        path=str(p),
        px4_version=version,
        version_text=text,
        hardware=str(info.get("ver_hw", "unknown")),
        vehicle_type=_vehicle_type(tables, ulog.initial_parameters),
        duration_s=(int(ulog.last_timestamp) - start_us) / 1e6,
        params=params,
        changed_params=changed,
        topic_rates_hz=rates,
        notes=tuple(notes),
    )
