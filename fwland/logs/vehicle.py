"""Which kind of vehicle flew a PX4 log, and so which land detector replays it.

PX4 runs the fixed-wing land detector on fixed wings and the multicopter one on multicopters and
on every VTOL (``VtolLandDetector`` derives from ``MulticopterLandDetector``; it only switches
the multicopter stages off in fixed-wing flight). :func:`classify` reads the log's own evidence,
strongest first, and says which it used:

1. ``vehicle_status`` (the commander's own view): ``is_vtol``, then the most common
   ``vehicle_type`` (1 rotary wing, 2 fixed wing, 3 rover, 4 airship), or ``is_rotary_wing`` in
   logs older than v1.10;
2. the ``MAV_TYPE`` parameter (MAVLink ``MAV_TYPE``: 1 fixed wing, 2/3/4/13/14/15/29
   multirotors and helicopters, 19-25 VTOLs, 10/11/12 rovers and boats);
3. ``VT_TYPE`` in the logged parameters: PX4 logs only the parameters a running module asked
   for, and only the VTOL attitude controller asks for VT_TYPE;
4. ``SYS_AUTOSTART`` in the ranges of PX4's airframe numbering (``ROMFS/px4fmu_common/
   init.d/airframes``: 2000-2499 planes, 2500-2599 airships, 3000-3999 flying wings,
   4000-12999 multirotors, 13000-13999 VTOLs, 14000-16999 tricopters, coaxials and helicopters,
   24000-24999 dodecarotors, 50000-59999 rovers, 60000-60999 boats). SITL airframes
   (``init.d-posix``, e.g. 4004 a Gazebo standard VTOL) do not follow these ranges, so
   SYS_AUTOSTART is not used on SITL logs.

Pure: works on the log's tables (``(topic, multi_id)`` -> field -> array) and parameters.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

#: vehicle_status.vehicle_type (PX4 msg).
VEHICLE_TYPES = {0: "unknown", 1: "rotary wing", 2: "fixed wing", 3: "rover", 4: "airship"}
#: vehicle_status.vehicle_type of a VTOL flying as a fixed wing.
VEHICLE_TYPE_FIXED_WING = 2
#: MAVLink MAV_TYPE values -> kind.
MAV_TYPES: Mapping[int, str] = {
    1: "fixed wing",
    2: "multicopter",  # quadrotor
    3: "multicopter",  # coaxial
    4: "multicopter",  # helicopter
    13: "multicopter",  # hexarotor
    14: "multicopter",  # octorotor
    15: "multicopter",  # tricopter
    29: "multicopter",  # dodecarotor
    10: "rover",
    11: "boat",
    12: "submarine",
    **dict.fromkeys(range(19, 26), "VTOL"),
}
#: PX4 airframe numbering (SYS_AUTOSTART), inclusive ranges -> kind; not for SITL logs.
AUTOSTART_RANGES: tuple[tuple[int, int, str], ...] = (
    (2000, 2499, "fixed wing"),
    (2500, 2599, "airship"),
    (3000, 3999, "fixed wing"),
    (4000, 12999, "multicopter"),
    (13000, 13999, "VTOL"),
    (14000, 16999, "multicopter"),
    (24000, 24999, "multicopter"),
    (50000, 59999, "rover"),
    (60000, 60999, "boat"),
)
#: Which land detector PX4 runs on each kind (None: neither).
DETECTORS = {"fixed wing": "fixed-wing", "multicopter": "multicopter", "VTOL": "multicopter"}


@dataclass(frozen=True)
class VehicleKind:
    """What flew the log: ``kind`` ("fixed wing", "multicopter", "VTOL", "rover", ... or
    "unknown"), the ``evidence`` it was read from, and the land detector PX4 runs on it."""

    kind: str
    evidence: str

    @property
    def detector(self) -> str | None:
        """``"fixed-wing"``, ``"multicopter"`` or None (PX4 runs neither on this vehicle)."""
        return DETECTORS.get(self.kind)

    def __str__(self) -> str:
        return f"{self.kind} ({self.evidence})"


def classify(
    tables: Mapping[Any, Mapping[str, Any]], params: Mapping[str, Any], *, sitl: bool = False
) -> VehicleKind:
    """The vehicle of a log from its tables and initial parameters (module docstring).

    ``sitl``: the log is from PX4's simulator (``ver_hw`` PX4_SITL): SYS_AUTOSTART is not
    evidence there.
    """
    vs = tables.get(("vehicle_status", 0))
    if vs is not None and len(vs.get("timestamp", ())):
        if "is_vtol" in vs and np.any(np.asarray(vs["is_vtol"])):
            return VehicleKind("VTOL", "vehicle_status.is_vtol = 1")
        if "vehicle_type" in vs:
            types, counts = np.unique(np.asarray(vs["vehicle_type"]), return_counts=True)
            code = int(types[np.argmax(counts)])
            name = VEHICLE_TYPES.get(code, "unknown")
            kind = "multicopter" if name == "rotary wing" else name
            if kind != "unknown":
                return VehicleKind(kind, f"vehicle_status.vehicle_type = {code} ({name})")
        elif "is_rotary_wing" in vs:
            rw = bool(np.any(np.asarray(vs["is_rotary_wing"])))
            kind = "multicopter" if rw else "fixed wing"
            return VehicleKind(kind, f"vehicle_status.is_rotary_wing = {int(rw)}")
    if "MAV_TYPE" in params:
        code = int(params["MAV_TYPE"])
        if code in MAV_TYPES:
            return VehicleKind(MAV_TYPES[code], f"parameter MAV_TYPE = {code}")
    if "VT_TYPE" in params:
        return VehicleKind(
            "VTOL", f"parameter VT_TYPE = {int(params['VT_TYPE'])} (the VTOL controller ran)"
        )
    if "SYS_AUTOSTART" in params and not sitl:
        code = int(params["SYS_AUTOSTART"])
        for lo, hi, kind in AUTOSTART_RANGES:
            if lo <= code <= hi:
                return VehicleKind(kind, f"parameter SYS_AUTOSTART = {code} ({lo}-{hi})")
    return VehicleKind("unknown", "no vehicle_status, MAV_TYPE, VT_TYPE or SYS_AUTOSTART")


def fixed_wing_mode(vehicle_status: Mapping[str, Any]) -> Any:
    """Per ``vehicle_status`` sample: a VTOL flies as a fixed wing (``vehicle_type`` 2, or
    ``is_rotary_wing`` 0 in older logs), where PX4's VtolLandDetector switches the multicopter
    stages off. None when the table has neither field."""
    if "vehicle_type" in vehicle_status:
        return np.asarray(vehicle_status["vehicle_type"]) == VEHICLE_TYPE_FIXED_WING
    if "is_rotary_wing" in vehicle_status:
        return np.asarray(vehicle_status["is_rotary_wing"]) == 0
    return None
