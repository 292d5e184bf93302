"""A PX4 log's detector inputs as plain arrays, and their resampling to detector cycles (SPEC 10).

Pure numpy: :class:`Topic` (one numpy array per field, pyulog-style) and the containers
:func:`fwland.logs.ulog.read_ulog` fills, plus :func:`resample`, which steps a cycle clock at the
firmware's detector rate and holds each topic's last logged value (never run the filters at the
logged rate). Tests build :class:`Topic` arrays directly, without a log file.

Limits of a replay (deliberate, documented, tested):

- The cycle clock is a regular grid at the profile rate, phase-anchored at the first logged
  local-position sample. The firmware ran once per local-position publication, whose times are
  only partly logged (10 Hz of ~100 Hz), so cycle phase is known to about one cycle.
- Sub-sampled topics are held: an input reaches the filters up to one logging interval late.
  The attitude too (vehicle_attitude is logged at 20 Hz by default; on board the land detector
  takes the newest of a much faster topic).
- Staleness: the logger writes at most one sample per logging interval, so a logged gap up to
  that interval says nothing about the topic's real age. The age used for timeouts is therefore
  ``max(0, t - t_last_logged - interval)`` with ``interval`` the topic's median logged spacing:
  the smallest age consistent with the log. A topic that really stopped trips its timeout at most
  one logging interval late.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.arrays import FloatArray, hold
from fwland.core.errors import InputFileError
from fwland.detector.inputs import DetectorInputs

#: SPEC 2.2: airspeed older than 1 s is invalid (PX4 FixedwingLandDetector).
AIRSPEED_TIMEOUT_S = 1.0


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
    None: launch_waiting 0). attitude: q0..q3 from vehicle_attitude.q (or None: no attitude,
    q_received 0; px4-main then refuses the replay).
    """

    lpos: Topic
    accel: Topic
    gyro: Topic
    airspeed: Topic | None = None
    armed: Topic | None = None
    launch: Topic | None = None
    attitude: Topic | None = None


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
    release_type: int | None = None  # low byte of ver_sw_release: 0 dev, 64 alpha, ... 255
    branch: str = ""  # ver_sw_branch (logged only when the build had a branch name)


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


def held(topic: Topic, t_cycle_s: FloatArray, fill: float = np.nan) -> dict[str, FloatArray]:
    """Each field of ``topic`` held at ``t_cycle_s`` (``fill`` before the first sample), plus
    ``age_s``: the smallest real age consistent with the logging interval (module docstring)."""
    out = {name: hold(topic.t_s, arr, t_cycle_s, fill) for name, arr in topic.values.items()}
    age = t_cycle_s - hold(topic.t_s, topic.t_s, t_cycle_s, -np.inf)  # inf before the first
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
    if topics.attitude is not None:  # held like every topic: PX4's copy() takes the newest
        att = held(topics.attitude, t)
        cols |= {f"q{i}": att[f"q{i}"] for i in range(4)}
        cols["q_received"] = np.isfinite(att["age_s"])  # from the first logged sample on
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
