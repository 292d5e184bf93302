"""MulticopterInputs: the multicopter detector-cycle table, one row per detector cycle.

The hand-over point between the world (CSV files, PX4 logs) and the multicopter detector, like
:class:`fwland.detector.inputs.DetectorInputs` for the fixed-wing one. Each row holds what
``MulticopterLandDetector`` holds in that cycle: the last value of every topic it reads (a
topic's last message is re-read every cycle; the detector treats a repeated message like PX4
treats "no new message", see docs/multicopter.md). Columns are documented in
:data:`MC_COLUMN_DOCS` (the ``fwland detect --vehicle multicopter`` help and docs/multicopter.md
show the same text). Arrays are read-only; time on axis 0; ``t_s`` is time since boot (>= 0,
strictly increasing).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.arrays import freeze_fields

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

_F, _B = np.float64, np.bool_
NAN = float("nan")

#: Columns in documentation order: (dtype, required, default when optional). ``z_deriv_m_s``
#: defaults to ``vz_m_s`` (see :meth:`MulticopterInputs.from_columns`).
MC_COLUMNS: dict[str, tuple[Any, bool, float]] = {
    "t_s": (_F, True, NAN),
    "armed": (_B, True, NAN),
    "thrust_norm": (_F, True, NAN),
    "hte_hover_thrust_norm": (_F, False, NAN),
    "hte_valid": (_B, False, 0.0),
    "hte_age_s": (_F, False, 0.0),
    "vx_m_s": (_F, True, NAN),
    "vy_m_s": (_F, True, NAN),
    "vz_m_s": (_F, True, NAN),
    "z_deriv_m_s": (_F, False, NAN),
    "v_xy_valid": (_B, False, 1.0),
    "v_z_valid": (_B, False, 1.0),
    "xy_valid": (_B, False, 1.0),
    "z_valid": (_B, False, 1.0),
    "lpos_age_s": (_F, False, 0.0),
    "wx_rad_s": (_F, True, NAN),
    "wy_rad_s": (_F, True, NAN),
    "wz_rad_s": (_F, True, NAN),
    "ax_m_s2": (_F, True, NAN),
    "ay_m_s2": (_F, True, NAN),
    "az_m_s2": (_F, True, NAN),
    "climb_rate_control": (_B, True, NAN),
    "vz_sp_m_s": (_F, False, NAN),
    "vz_sp_age_s": (_F, False, 0.0),
    "range_sensor": (_B, False, 0.0),
    "dist_bottom_valid": (_B, False, 0.0),
    "dist_bottom_m": (_F, False, NAN),
    "rotary_wing": (_B, False, 1.0),
}

#: One line per column: unit and meaning (CLI help, docs/multicopter.md).
MC_COLUMN_DOCS: dict[str, str] = {
    "t_s": "s, time since boot (>= 0), strictly increasing",
    "armed": "0/1, armed input (auto-disarm inside fwland can override it)",
    "thrust_norm": "collective thrust setpoint 0..1: -vehicle_thrust_setpoint.xyz[2] (v1.14+) "
    "or actuator_controls_0.control[3]",
    "hte_hover_thrust_norm": "hover_thrust of the last hover_thrust_estimate message (nan: none)",
    "hte_valid": "0/1, that message's valid flag [0]",
    "hte_age_s": "s, age of that message (>= 0) [0]",
    "vx_m_s": "m/s, NED velocity north (nan allowed)",
    "vy_m_s": "m/s, NED velocity east (nan allowed)",
    "vz_m_s": "m/s, NED velocity down (nan allowed)",
    "z_deriv_m_s": "m/s, vehicle_local_position.z_deriv [vz_m_s]",
    "v_xy_valid": "0/1, horizontal velocity valid [1]",
    "v_z_valid": "0/1, vertical velocity valid [1]",
    "xy_valid": "0/1, horizontal position valid (position lock, <= v1.10) [1]",
    "z_valid": "0/1, altitude valid (z_deriv fallback, altitude lock) [1]",
    "lpos_age_s": "s, age of the local position (>= 0; nan: never received) [0]",
    "wx_rad_s": "rad/s, body roll rate",
    "wy_rad_s": "rad/s, body pitch rate",
    "wz_rad_s": "rad/s, body yaw rate (used only by <= v1.10)",
    "ax_m_s2": "m/s^2, body x specific force incl. gravity (free fall)",
    "ay_m_s2": "m/s^2, body y specific force",
    "az_m_s2": "m/s^2, body z specific force (-9.81 at rest)",
    "climb_rate_control": "0/1, vehicle_control_mode.flag_control_climb_rate_enabled",
    "vz_sp_m_s": "m/s, vertical velocity setpoint, positive down: trajectory_setpoint (v1.12+) "
    "or vehicle_local_position_setpoint (<= v1.11) (nan: none)",
    "vz_sp_age_s": "s, age of that setpoint (>= 0; only <= v1.10 checks it) [0]",
    "range_sensor": "0/1, dist_bottom_sensor_bitfield has the range-sensor bit [0]",
    "dist_bottom_valid": "0/1, distance to ground valid [0]",
    "dist_bottom_m": "m, distance to ground (nan allowed) [nan]",
    "rotary_wing": "0/1, 0 while a VTOL flies as a fixed wing (vehicle_status.vehicle_type): "
    "maybe landed and landed are then 'not armed', free fall is off [1]",
}

#: Columns whose values are ages (>= 0).
AGE_COLUMNS = ("hte_age_s", "lpos_age_s", "vz_sp_age_s")


@dataclass(frozen=True)
class MulticopterInputs:
    """Inputs of each multicopter detector cycle. Units as in the field names."""

    t_s: FloatArray
    armed: BoolArray
    thrust_norm: FloatArray
    hte_hover_thrust_norm: FloatArray
    hte_valid: BoolArray
    hte_age_s: FloatArray
    vx_m_s: FloatArray
    vy_m_s: FloatArray
    vz_m_s: FloatArray
    z_deriv_m_s: FloatArray
    v_xy_valid: BoolArray
    v_z_valid: BoolArray
    xy_valid: BoolArray
    z_valid: BoolArray
    lpos_age_s: FloatArray
    wx_rad_s: FloatArray
    wy_rad_s: FloatArray
    wz_rad_s: FloatArray
    ax_m_s2: FloatArray
    ay_m_s2: FloatArray
    az_m_s2: FloatArray
    climb_rate_control: BoolArray
    vz_sp_m_s: FloatArray
    vz_sp_age_s: FloatArray
    range_sensor: BoolArray
    dist_bottom_valid: BoolArray
    dist_bottom_m: FloatArray
    rotary_wing: BoolArray

    def __post_init__(self) -> None:
        freeze_fields(self, "t_s", dtypes={k: v[0] for k, v in MC_COLUMNS.items()})
        name = type(self).__name__
        for col in MC_COLUMNS:
            if getattr(self, col).ndim != 1:
                raise ValueError(f"{name}.{col} must be 1-D, got shape {getattr(self, col).shape}")
        t = self.t_s
        if not np.all(np.isfinite(t)) or (t.size and t[0] < 0):
            raise ValueError(f"{name}.t_s must be finite time since boot (>= 0)")
        if t.size > 1 and not np.all(np.diff(t) > 0):
            bad = int(np.argmax(~(np.diff(t) > 0))) + 1
            raise ValueError(
                f"{name}.t_s must be strictly increasing; row {bad} has t_s={t[bad]!r} after "
                f"{t[bad - 1]!r}"
            )
        for col in AGE_COLUMNS:
            age = getattr(self, col)
            finite_or_nan = np.isnan(age) if col == "lpos_age_s" else np.zeros(age.shape, bool)
            bad_rows = ~((age >= 0) & np.isfinite(age)) & ~finite_or_nan
            if bad_rows.any():
                row = int(np.argmax(bad_rows))
                raise ValueError(
                    f"{name}.{col} must be a finite age >= 0; row {row} has {age[row]!r}"
                )

    @property
    def n(self) -> int:
        """Number of detector cycles."""
        return int(self.t_s.shape[0])

    @classmethod
    def from_columns(cls, columns: dict[str, Any]) -> MulticopterInputs:
        """Build from a dict of arrays; optional columns missing get their default."""
        missing = [k for k, (_, req, _) in MC_COLUMNS.items() if req and k not in columns]
        if missing:
            raise ValueError(f"missing required multicopter column(s): {', '.join(missing)}")
        n = len(columns["t_s"])
        kw: dict[str, Any] = {}
        for name, (dtype, _req, default) in MC_COLUMNS.items():
            if name in columns:
                kw[name] = np.asarray(columns[name], dtype=dtype)
            elif name == "z_deriv_m_s":
                kw[name] = np.asarray(columns["vz_m_s"], dtype=dtype)
            else:
                kw[name] = np.full(n, default, dtype=dtype)
        return cls(**kw)

    def columns(self) -> dict[str, npt.NDArray[Any]]:
        """All columns in documentation order."""
        return {name: getattr(self, name) for name in MC_COLUMNS}


def mc_rate_note(inputs: MulticopterInputs, rate_hz: float, profile_name: str) -> str | None:
    """A warning when the rows are not at the profile's cycle rate, else None.

    The multicopter stages count time, not cycles, so a wrong rate changes the delays only by
    the cycle quantisation; the note says so. Tolerance 20 % of the median interval.
    """
    if inputs.n < 3:
        return None
    row_hz = 1.0 / float(np.median(np.diff(inputs.t_s)))
    if abs(row_hz / rate_hz - 1.0) <= 0.2:
        return None
    return (
        f"rows are at {row_hz:.4g} Hz but {profile_name} ran its detector at {rate_hz:g} Hz; "
        "the stage times are in microseconds, so only their quantisation to the rows changes"
    )
