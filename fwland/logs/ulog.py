"""PX4 ULog -> the detector's inputs as logged (SPEC 10). The only module that imports pyulog.

pyulog is an optional extra (``pip install "fwland[ulog]"``) and is imported lazily, so the rest of
fwland works without it. :func:`read_ulog` reads a log into plain arrays
(:class:`~fwland.logs.topics.LogTopics`, one :class:`~fwland.logs.topics.Topic` per detector
input, with canonical field names), the logged reference transitions
(``vehicle_land_detected.landed``, else the commander's "Takeoff detected" / "Landing detected"
messages) and :class:`~fwland.logs.topics.LogMeta` (firmware version, parameters, vehicle type,
rates, notes). :func:`fwland.logs.topics.resample` turns them into detector cycles.

Acceleration falls back to ``sensor_combined`` (raw, unfiltered) when ``vehicle_acceleration``
is not logged; gyro likewise. Each fallback is recorded in ``LogMeta.notes``.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import struct
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from fwland.core.arrays import FloatArray
from fwland.core.errors import FwlandError, InputFileError
from fwland.logs.topics import (
    LogData,
    LogMeta,
    LogReference,
    LogTopics,
    Topic,
    Transition,
    transitions_from_series,
)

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
#: ULog file header: 7 magic bytes, version byte, uint64 timestamp (ULog spec).
ULOG_HEADER_SIZE = 16
ULOG_MAGIC = b"ULog\x01\x12\x35"
#: ver_sw_release low byte: 255 release, 192+ RC, 128+ beta, 64+ alpha, 0 development.
RELEASE_TYPES = ((255, ""), (192, "rc"), (128, "beta"), (64, "alpha"), (0, "dev"))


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
    with p.open("rb") as fh:
        head = fh.read(ULOG_HEADER_SIZE)
    if len(head) < ULOG_HEADER_SIZE or head[:7] != ULOG_MAGIC:
        raise InputFileError(f"{p}: not a PX4 ULog file (no ULog header); pass a .ulg log")
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # pyulog prints its own warnings
            ulog = pyulog.ULog(str(p))
    except Exception as exc:  # pyulog raises bare exceptions on broken files
        raise InputFileError(f"{p}: cannot parse the ULog ({exc}); the file is corrupt") from exc
    if getattr(ulog, "file_corruption", False):
        raise InputFileError(
            f"{p}: the ULog is corrupt (pyulog found invalid messages); re-download the log"
        )
    end = _truncated_at(p)
    if end is not None:
        msg = f"{p}: the ULog is truncated (the last message is cut off at byte {end})"
        if not allow_truncated:
            raise InputFileError(f"{msg}; pass --allow-truncated to replay its readable part")
        notes.append(f"{msg}; replayed the readable part")
    if not ulog.data_list:
        raise InputFileError(f"{p}: the ULog contains no logged data")
    return ulog


def _truncated_at(p: Path) -> int | None:
    """Byte offset where a message runs past the end of the file, or None if it ends cleanly."""
    data = p.read_bytes()
    pos, n = ULOG_HEADER_SIZE, len(data)
    while pos + 3 <= n:
        (size,) = struct.unpack_from("<H", data, pos)
        if pos + 3 + size > n:
            return pos
        pos += 3 + size
    return pos if pos != n else None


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


def read_topic(path: str | Path, topic: str, fields: tuple[str, ...], multi_id: int = 0) -> Topic:
    """One logged topic's ``fields`` as a :class:`Topic` (times in s since the log start), for
    studies that need more than the detector's inputs (throttle, raw sensors). Fields missing
    from the log are an :class:`InputFileError` naming them."""
    p = Path(path)
    if not p.is_file():
        raise InputFileError(f"{p}: no such log file")
    ulog = _open(p, False, [])
    tables = {(d.name, d.multi_id): d.data for d in ulog.data_list}
    data = tables.get((topic, multi_id))
    if data is None:
        raise InputFileError(f"{p}: topic {topic!r} (instance {multi_id}) is not in the log")
    missing = [f for f in fields if f not in data]
    if missing:
        raise InputFileError(f"{p}: {topic} has no field(s) {', '.join(missing)}")
    values = {f: np.asarray(data[f], dtype=np.float64) for f in fields}
    return Topic(f"{topic}", _t(data, int(ulog.start_timestamp)), values)
