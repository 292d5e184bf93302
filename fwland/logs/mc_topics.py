"""A multicopter or VTOL log's land-detector inputs as logged, and what stands in for missing ones.

:func:`mc_topics` maps a parsed log's tables (``(topic, multi_id)`` -> field -> array, from
:func:`fwland.logs.ulog.read_raw`) to the topics PX4's ``MulticopterLandDetector`` reads
(docs/replay.md has the table): each input is a :class:`Series` (sample times in integer
microseconds since boot, canonical fields). Where the firmware's own topic is not logged the
next best one is used, or a value is assumed; every such choice is a :class:`Substitution`
saying what stood in, what was assumed and what it costs. What PX4 itself decided is read by
:mod:`fwland.logs.mc_logged`.

Which topic a release read: the collective thrust is ``-vehicle_thrust_setpoint.xyz[2]`` from
v1.14 (instance 0: a VTOL publishes its multicopter thrust there) and
``actuator_controls_0.control[3]`` before; the descent setpoint is ``trajectory_setpoint``
from v1.12 (``velocity[2]``, ``vz`` in v1.12) and ``vehicle_local_position_setpoint.vz``
before (PX4 ``src/modules/land_detector/MulticopterLandDetector.cpp``, docs/multicopter.md).
Pure numpy.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.errors import InputFileError
from fwland.logs.topics import Substitution
from fwland.logs.vehicle import fixed_wing_mode

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
Tables = Mapping[tuple[str, int], Mapping[str, Any]]

#: Profiles whose firmware reads vehicle_thrust_setpoint (v1.14+); older: actuator_controls_0.
THRUST_SETPOINT_PROFILES = ("px4-mc-1.18", "px4-mc-1.16")
#: Profiles whose firmware reads trajectory_setpoint (v1.12+); older: the local-position setpoint.
TRAJECTORY_PROFILES = ("px4-mc-1.18", "px4-mc-1.16", "px4-mc-1.13", "px4-mc-1.12")
#: vehicle_local_position.dist_bottom_sensor_bitfield bit of a range sensor (PX4 msg).
DIST_BOTTOM_SENSOR_RANGE = 1
#: vehicle_status.arming_state "armed" (PX4 msg, all releases).
ARMING_STATE_ARMED = 2
#: vehicle_status.nav_state values under which PX4 controls the climb rate (PX4 msg: ALTCTL,
#: POSCTL, AUTO_MISSION, AUTO_LOITER, AUTO_RTL, AUTO_TAKEOFF, AUTO_LAND, AUTO_FOLLOW_TARGET,
#: AUTO_PRECLAND, ORBIT, AUTO_VTOL_TAKEOFF, DESCEND).
CLIMB_RATE_NAV_STATES = (1, 2, 3, 4, 5, 12, 17, 18, 19, 20, 21, 22, 23)
#: A topic logged more sparsely than this (mean interval, s) while it matters is "sparse".
SPARSE_INTERVAL_S = 2.0


@dataclass(frozen=True)
class Series:
    """One logged source of a detector input: ``t_us`` (k,) sorted microseconds since boot,
    ``values`` field -> (k,) float64; ``source`` names the topic and field(s)."""

    source: str
    t_us: IntArray
    values: Mapping[str, FloatArray]

    def __post_init__(self) -> None:
        t = np.asarray(self.t_us, dtype=np.int64)
        if t.ndim != 1 or t.size == 0:
            raise ValueError(f"Series {self.source}: t_us must be a non-empty 1-D array")
        order = np.argsort(t, kind="stable")
        object.__setattr__(self, "t_us", t[order])
        vals = {k: np.asarray(v, dtype=np.float64)[order] for k, v in self.values.items()}
        for k, v in vals.items():
            if v.shape != t.shape:
                raise ValueError(f"Series {self.source}.{k}: shape {v.shape}, t_us {t.shape}")
        object.__setattr__(self, "values", vals)

    @property
    def interval_s(self) -> float:
        """Median logged spacing (s), 0 for one sample."""
        return float(np.median(np.diff(self.t_us))) / 1e6 if self.t_us.size > 1 else 0.0

    @property
    def rate_hz(self) -> float:
        """Mean logged rate (Hz), 0 for one sample."""
        span = float(self.t_us[-1] - self.t_us[0]) / 1e6
        return (self.t_us.size - 1) / span if span > 0 else 0.0


@dataclass(frozen=True)
class McLogTopics:
    """The multicopter detector's inputs as logged (fields in :func:`mc_topics`)."""

    thrust: Series  # thrust
    lpos: Series | None  # vx vy vz z_deriv v_xy_valid v_z_valid xy_valid z_valid, dist_bottom*
    gyro: Series | None  # x y z [rad/s]
    accel: Series | None  # x y z [m/s^2]
    armed: Series | None  # armed 0/1
    control: Series | None  # climb 0/1
    setpoint: Series | None  # vz [m/s, down] (nan allowed)
    hte: Series | None  # hover, valid
    status: Series | None  # fixed_wing 0/1 (VTOL), armed_time_us, takeoff_time_us
    takeoff: Series | None  # state (takeoff_status; reported, not read by the stages)
    substitutions: tuple[Substitution, ...] = ()
    vtol: bool = False

    def used(self) -> tuple[Series, ...]:
        """Every logged series the replay reads, for the printed input rates."""
        names = ("thrust", "lpos", "gyro", "accel", "armed", "control", "setpoint", "hte")
        return tuple(s for s in (getattr(self, n) for n in names) if s is not None)


def times_us(data: Mapping[str, Any]) -> IntArray:
    return np.asarray(data["timestamp"]).astype(np.int64)


def logged_table(tables: Tables, name: str, *fields: str) -> Mapping[str, Any] | None:
    data = tables.get((name, 0))
    if data is None or len(data.get("timestamp", ())) == 0:
        return None
    return data if all(f in data for f in fields) else None


def floats(data: Mapping[str, Any], name: str) -> FloatArray:
    return np.asarray(data[name], dtype=np.float64)


def mc_topics(
    tables: Tables, profile: str, params: Mapping[str, float], *, vtol: bool = False
) -> McLogTopics:
    """The detector inputs of a multicopter / VTOL log for ``profile`` (module docstring);
    ``vtol``: the vehicle is a VTOL (:func:`fwland.logs.vehicle.classify`), whose flight mode
    switches the multicopter stages.

    Raises :class:`InputFileError` when there is no thrust at all (nothing can stand in).
    """
    subs: list[Substitution] = []
    thrust = _thrust(tables, profile, subs)
    lpos = _lpos(tables, profile, subs)
    gyro = _imu(tables, "vehicle_angular_velocity", "gyro_rad", "body rates", subs)
    accel = _imu(tables, "vehicle_acceleration", "accelerometer_m_s2", "specific force", subs)
    status = _status(tables, vtol)
    if vtol and (status is None or "fixed_wing" not in status.values):
        subs.append(
            Substitution(
                "VTOL flight mode",
                "vehicle_status.vehicle_type not logged",
                "hover throughout (the multicopter stages always run)",
                "in fixed-wing flight the replay can detect landings PX4 could not",
            )
        )
        vtol = False
    return McLogTopics(
        thrust=thrust,
        lpos=lpos,
        gyro=gyro,
        accel=accel,
        armed=_armed(tables, subs),
        control=_control(tables, subs),
        setpoint=_setpoint(tables, profile, subs),
        hte=_hte(tables, profile, params, subs),
        status=status,
        takeoff=_takeoff(tables),
        substitutions=tuple(subs),
        vtol=vtol,
    )


def _thrust(tables: Tables, profile: str, subs: list[Substitution]) -> Series:
    new = profile in THRUST_SETPOINT_PROFILES
    firmware = "vehicle_thrust_setpoint.xyz[2]" if new else "actuator_controls_0.control[3]"
    candidates = [
        ("vehicle_thrust_setpoint", "xyz[2]", -1.0),
        ("actuator_controls_0", "control[3]", 1.0),
        ("vehicle_attitude_setpoint", "thrust_body[2]", -1.0),
        ("vehicle_attitude_setpoint", "thrust", 1.0),
    ]
    if not new:
        candidates[0], candidates[1] = candidates[1], candidates[0]
    for topic, fld, sign in candidates:
        data = logged_table(tables, topic, fld)
        if data is None:
            continue
        source = f"{'-' if sign < 0 else ''}{topic}.{fld}"
        if f"{topic}.{fld}" != firmware:
            cost = (
                "the attitude setpoint's thrust is the rate controller's input, not its output "
                "(equal in steady hover, differs during fast thrust changes)"
                if topic == "vehicle_attitude_setpoint"
                else "none if the vehicle's controller published both (same collective thrust)"
            )
            subs.append(Substitution("thrust", source, f"{firmware} = {source}", cost))
        return Series(source, times_us(data), {"thrust": sign * floats(data, fld)})
    raise InputFileError(
        "no collective thrust in the log (vehicle_thrust_setpoint, actuator_controls_0 or "
        "vehicle_attitude_setpoint): every multicopter stage needs it, nothing can replace it"
    )


_LPOS_DEFAULTS = {"v_xy_valid": 1.0, "v_z_valid": 1.0, "xy_valid": 1.0, "z_valid": 1.0}


def _lpos(tables: Tables, profile: str, subs: list[Substitution]) -> Series | None:
    data = logged_table(tables, "vehicle_local_position", "vx", "vy", "vz")
    if data is None:
        subs.append(
            Substitution(
                "local position",
                "not logged",
                "never received: vertical movement every cycle, no horizontal check",
                "ground contact is never reconstructed; maybe landed only after 8 s of "
                "minimal thrust (PX4's rule without a vertical estimate)",
            )
        )
        return None
    vals = {k: floats(data, k) for k in ("vx", "vy", "vz")}
    for k, default in _LPOS_DEFAULTS.items():
        vals[k] = floats(data, k) if k in data else np.full(vals["vx"].shape, default)
    missing = [k for k in _LPOS_DEFAULTS if k not in data]
    if missing:
        subs.append(
            Substitution(
                "local position validity",
                f"{', '.join(missing)} not logged",
                "valid",
                "an invalid estimate would have counted as moving (vz) or not moving (v_xy)",
            )
        )
    if "z_deriv" in data:
        vals["z_deriv"] = floats(data, "z_deriv")
    elif profile in THRUST_SETPOINT_PROFILES:  # only v1.14+ reads it, as a fallback
        subs.append(
            Substitution(
                "vertical movement",
                "vehicle_local_position.z_deriv not logged",
                "z_deriv = vz",
                "the z_deriv fallback (v1.14+) cannot clear a biased vz",
            )
        )
    if "dist_bottom" in data and "dist_bottom_valid" in data:
        vals["dist_bottom"] = floats(data, "dist_bottom")
        vals["dist_bottom_valid"] = floats(data, "dist_bottom_valid")
    if "dist_bottom_sensor_bitfield" in data:
        bits = np.asarray(data["dist_bottom_sensor_bitfield"]).astype(np.int64)
        vals["range_sensor"] = ((bits & DIST_BOTTOM_SENSOR_RANGE) > 0).astype(np.float64)
    elif profile in TRAJECTORY_PROFILES:  # v1.12+ has range-sensor rules
        present = logged_table(tables, "distance_sensor") is not None
        vals["range_sensor"] = np.full(vals["vx"].shape, float(present))
        subs.append(
            Substitution(
                "range sensor",
                "dist_bottom_sensor_bitfield not logged: "
                + ("a distance_sensor is logged" if present else "no distance_sensor logged"),
                "present" if present else "absent",
                "the x3 stage times and the 1 m check follow that guess",
            )
        )
    return Series("vehicle_local_position", times_us(data), vals)


def _imu(
    tables: Tables, firmware: str, raw: str, what: str, subs: list[Substitution]
) -> Series | None:
    for topic, base in ((firmware, "xyz"), ("sensor_combined", raw)):
        keys = [f"{base}[{i}]" for i in range(3)]
        data = logged_table(tables, topic, *keys)
        if data is None:
            continue
        if topic != firmware:
            subs.append(
                Substitution(
                    what,
                    f"{topic}.{base} ({firmware} not logged)",
                    "the raw sensor equals the filtered one",
                    "unfiltered: vibration can add rotation / free-fall cycles",
                )
            )
        vals = {ax: floats(data, k) for ax, k in zip("xyz", keys, strict=True)}
        return Series(f"{topic}.{base}", times_us(data), vals)
    gyro = what == "body rates"
    subs.append(
        Substitution(
            what,
            "not logged",
            "no rotation" if gyro else "1 g at rest (no free fall)",
            "the rotation check never blocks maybe landed"
            if gyro
            else "free fall is never detected",
        )
    )
    return None


def _armed(tables: Tables, subs: list[Substitution]) -> Series | None:
    data = logged_table(tables, "actuator_armed", "armed")
    if data is not None:
        return Series("actuator_armed.armed", times_us(data), {"armed": floats(data, "armed")})
    data = logged_table(tables, "vehicle_status", "arming_state")
    if data is not None:
        armed = (np.asarray(data["arming_state"]) == ARMING_STATE_ARMED).astype(np.float64)
        subs.append(
            Substitution(
                "armed",
                "vehicle_status.arming_state (actuator_armed not logged)",
                "armed while arming_state is ARMED",
                "none expected (both are the commander's state)",
            )
        )
        return Series("vehicle_status.arming_state", times_us(data), {"armed": armed})
    subs.append(
        Substitution("armed", "not logged", "armed throughout", "disarms and re-arms are not seen")
    )
    return None


def _control(tables: Tables, subs: list[Substitution]) -> Series | None:
    fld = "flag_control_climb_rate_enabled"
    data = logged_table(tables, "vehicle_control_mode", fld)
    if data is not None:
        return Series(f"vehicle_control_mode.{fld}", times_us(data), {"climb": floats(data, fld)})
    data = logged_table(tables, "vehicle_status", "nav_state")
    if data is not None:
        climb = np.isin(np.asarray(data["nav_state"]), CLIMB_RATE_NAV_STATES).astype(np.float64)
        subs.append(
            Substitution(
                "climb-rate control",
                "vehicle_status.nav_state (vehicle_control_mode not logged)",
                "climb-rate control in altitude, position and auto modes",
                "offboard and custom modes are taken as without climb-rate control",
            )
        )
        return Series("vehicle_status.nav_state", times_us(data), {"climb": climb})
    subs.append(
        Substitution(
            "climb-rate control",
            "not logged",
            "on throughout",
            "in a manual mode the minimal-thrust ceiling (MPC_MANTHR_MIN + 0.01) and the "
            "descent gate are wrong",
        )
    )
    return None


def _setpoint(tables: Tables, profile: str, subs: list[Substitution]) -> Series | None:
    order = [("trajectory_setpoint", "velocity[2]"), ("trajectory_setpoint", "vz")]
    order.append(("vehicle_local_position_setpoint", "vz"))
    if profile not in TRAJECTORY_PROFILES:
        order = [order[2], order[0], order[1]]
    firmware = f"{order[0][0]}"
    for topic, fld in order:
        data = logged_table(tables, topic, fld)
        if data is None:
            continue
        vz = floats(data, fld)
        if topic != firmware:
            what = (
                "the position controller's setpoint, NaN stretches (after ground contact) "
                "holding the last finite value"
                if topic == "vehicle_local_position_setpoint"
                else "the trajectory generator's setpoint"
            )
            subs.append(
                Substitution(
                    "descent setpoint",
                    f"{topic}.{fld} ({firmware} not logged)",
                    f"{firmware}'s vz = {what}",
                    "a descent the two setpoints disagree on is misread (the position "
                    "controller stops commanding one once it senses ground contact)",
                )
            )
            if topic == "vehicle_local_position_setpoint":
                vz = _forward_fill(vz)
        return Series(f"{topic}.{fld}", times_us(data), {"vz": vz})
    data = logged_table(tables, "vehicle_land_detected", "in_descend")
    if data is not None:  # PX4's own verdict, as a setpoint that passes / fails every threshold
        vz = np.where(floats(data, "in_descend") > 0.5, 100.0, -100.0)
        subs.append(
            Substitution(
                "descent setpoint",
                "vehicle_land_detected.in_descend (no setpoint topic logged)",
                "vz_sp = +100 m/s while PX4 said in_descend, -100 m/s otherwise",
                "known only at vehicle_land_detected's ~1 Hz snapshots, and it does not follow "
                "a --set/--grid of the descent threshold",
            )
        )
        return Series("vehicle_land_detected.in_descend", times_us(data), {"vz": vz})
    subs.append(
        Substitution(
            "descent setpoint",
            "not logged",
            "no descent commanded",
            "under climb-rate control ground contact needs maybe landed / landed already: "
            "landings are not reconstructed",
        )
    )
    return None


def _forward_fill(x: FloatArray) -> FloatArray:
    """NaN replaced by the last finite value before it (leading NaN kept)."""
    idx = np.where(np.isfinite(x), np.arange(x.size), -1)
    last = np.maximum.accumulate(idx)
    return np.where(last >= 0, x[np.maximum(last, 0)], np.nan)


def _hte(
    tables: Tables, profile: str, params: Mapping[str, float], subs: list[Substitution]
) -> Series | None:
    data = logged_table(tables, "hover_thrust_estimate", "hover_thrust", "valid")
    if data is not None:
        return Series(
            "hover_thrust_estimate",
            times_us(data),
            {"hover": floats(data, "hover_thrust"), "valid": floats(data, "valid")},
        )
    if profile in ("px4-mc-1.10", "px4-mc-1.8") or params.get("MPC_USE_HTE", 1.0) != 1.0:
        return None  # not read by that release / with MPC_USE_HTE = 0
    subs.append(
        Substitution(
            "hover thrust",
            "hover_thrust_estimate not logged",
            "MPC_THR_HOVER throughout, low-thrust factor 0.3 (no valid estimate)",
            "if PX4 had a valid estimate its ceilings used it (factor 0.6): ground contact "
            "later or missed",
        )
    )
    return None


def _status(tables: Tables, vtol: bool) -> Series | None:
    data = logged_table(tables, "vehicle_status")
    if data is None:
        return None
    vals: dict[str, FloatArray] = {}
    for k in ("armed_time", "takeoff_time"):
        if k in data:
            vals[f"{k}_us"] = np.asarray(data[k]).astype(np.int64).astype(np.float64)
    fw = fixed_wing_mode(data) if vtol else None
    if fw is not None:
        vals["fixed_wing"] = fw.astype(np.float64)
    if "in_transition_mode" in data:
        vals["in_transition"] = floats(data, "in_transition_mode")
    return Series("vehicle_status", times_us(data), vals)


def _takeoff(tables: Tables) -> Series | None:
    data = logged_table(tables, "takeoff_status", "takeoff_state")
    if data is None:
        return None
    return Series(
        "takeoff_status.takeoff_state", times_us(data), {"state": floats(data, "takeoff_state")}
    )
