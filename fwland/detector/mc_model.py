"""What the multicopter detector's two implementations share: PX4's constants, the float32
thresholds of one parameter point, and the output types (docs/multicopter.md).

:mod:`fwland.detector.mc_reference` (one cycle at a time, like the firmware) and
:mod:`fwland.detector.mc_fast` (many parameter points at once) both import this module and never
each other, except that the fast form runs the reference as its counted last resort
(:attr:`McGridOutput.reference_points`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.params import ParamSet
from fwland.core.profiles_mc import MulticopterProfile, get_mc_profile

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
F32 = np.float32

#: matrix::radians: deg * (float(M_PI) / 180.f), all float32 (as the fixed-wing detector).
DEG_TO_RAD_F32 = F32(F32(math.pi) / F32(180.0))
#: MulticopterLandDetector constants (v1.11+; the seed rules read LNDMC_FFALL_* instead).
FREEFALL_ACC_M_S2 = F32(2.0)
FREEFALL_TRIGGER_TIME_US = 300_000
DIST_FROM_GROUND_THRESHOLD_M = F32(1.0)
#: LAND_DETECTOR_LAND_PHASE_TIME_US: thresholds x2.5 this long after maybe landed (<= v1.12).
LAND_PHASE_TIME_US = 2_000_000
#: The thrust-and-rates-only rule: minimal thrust held this long.
MIN_THRUST_HOLD_US = 8_000_000
#: Local position and hover-thrust-estimate freshness (v1.11+).
FRESH_US = 1_000_000
#: The seed rules' setpoint freshness (``_is_climb_rate_enabled``).
SEED_SETPOINT_FRESH_US = 500_000
#: Range-sensor factor on the stage times (v1.12+).
RANGE_SENSOR_FACTOR = 3
#: Widening factor of the vertical and rotation thresholds.
WIDEN = F32(2.5)


@dataclass(frozen=True)
class McThresholds:
    """One parameter point, as the firmware holds it: float32 values, integer microseconds.

    ``z_vel_m_s`` is LNDMC_Z_VEL_MAX after the profile's load-time limit (``z_vel_limit``);
    ``stage_us[f]`` are the (ground contact, maybe landed, landed) trigger times for range
    factor ``f`` (1 or 3; equal when the profile has no range-sensor rules).
    """

    z_vel_m_s: np.float32
    xy_vel_m_s: np.float32
    rot_rad_s: np.float32
    thr_min: np.float32
    thr_hover: np.float32
    manthr_min: np.float32
    use_hte: bool
    land_speed_m_s: np.float32
    low_factor: np.float32  # seed rules: the low-thrust factor (0.3 or LNDMC_LOW_T_THR)
    min_factor: np.float32  # 0.1 or LNDMC_THR_RANGE
    ffall_acc_m_s2: np.float32
    ffall_us: int
    stage_us: dict[int, tuple[int, int, int]]
    disarm_land_s: float
    disarm_prflt_s: float


def _f32(params: ParamSet, name: str, default: float) -> np.float32:
    value = params.get(name)
    return F32(default if value is None else value)


def _stage_us(profile: MulticopterProfile, params: ParamSet, factor: int) -> tuple[int, int, int]:
    """Stage trigger times in microseconds for a range-sensor factor (1 or 3)."""
    if profile.fixed_stage_times_s is not None:
        base = [round(t * 1e6) for t in profile.fixed_stage_times_s]  # constants (350_ms)
        return (base[0] * factor, base[1] * factor, base[2] * factor)
    # _param_lndmc_trig_time.get() * 1_s / 3 * factor: float arithmetic, truncated to uint64
    t = F32(params["LNDMC_TRIG_TIME"]) * F32(1e6) / F32(3) * F32(factor)
    us = max(int(t), 0)
    return (us, us, us)


def thresholds(params: ParamSet) -> McThresholds:
    """The float32 thresholds of ``params`` (a multicopter :class:`ParamSet`)."""
    profile = get_mc_profile(params.profile)
    z = F32(params["LNDMC_Z_VEL_MAX"])
    land_speed = _f32(params, "MPC_LAND_SPEED", 0.0)
    if profile.z_vel_limit == "land_speed" and z > land_speed:
        z = land_speed
    elif profile.z_vel_limit == "crawl":
        upper = min(F32(params["MPC_LAND_CRWL"]), land_speed) / F32(1.2)
        if z > upper:
            z = F32(upper)
    low = profile.low_thrust_param
    mini = profile.minimal_thrust_param
    ffall_acc = FREEFALL_ACC_M_S2
    ffall_us = FREEFALL_TRIGGER_TIME_US
    if profile.freefall_params:
        ffall_acc = F32(params["LNDMC_FFALL_THR"])
        ffall_us = max(int(F32(1e6) * F32(params["LNDMC_FFALL_TTRI"])), 0)
    factors = (1, RANGE_SENSOR_FACTOR) if profile.range_sensor_rules else (1,)
    stage = {f: _stage_us(profile, params, f) for f in factors}
    if not profile.range_sensor_rules:
        stage[RANGE_SENSOR_FACTOR] = stage[1]
    return McThresholds(
        z_vel_m_s=F32(z),
        xy_vel_m_s=F32(params["LNDMC_XY_VEL_MAX"]),
        rot_rad_s=F32(F32(params["LNDMC_ROT_MAX"]) * DEG_TO_RAD_F32),
        thr_min=F32(params["MPC_THR_MIN"]),
        thr_hover=F32(params["MPC_THR_HOVER"]),
        manthr_min=F32(params["MPC_MANTHR_MIN"]),
        use_hte=bool(params.get("MPC_USE_HTE", 0.0) == 1.0),
        land_speed_m_s=land_speed,
        low_factor=F32(params[low]) if low else F32(0.3),
        min_factor=F32(params[mini]) if mini else F32(0.1),
        ffall_acc_m_s2=ffall_acc,
        ffall_us=ffall_us,
        stage_us=stage,
        disarm_land_s=params["COM_DISARM_LAND"],
        disarm_prflt_s=params["COM_DISARM_PRFLT"],
    )


@dataclass(frozen=True)
class McStart:
    """The detector's and the commander's state before the first row (default: PX4's boot).

    PX4 boots with the three stages True (landed) and disarmed. A log that starts mid-flight,
    or armed, was recorded by a detector that had been running long before; a replay sets its
    start from the log (docs/replay.md) so the first rows do not replay a boot that never
    happened.

    Attributes:
        ground_contact, maybe_landed, landed: the stage (Hysteresis) states before the first
            row, with no change pending.
        armed_since_s: ``None``: disarmed before the first row (an armed first row is an
            arming). Else armed since this time (s, the clock of ``t_s``, at or before the
            first row): no arming edge at the first row, and COM_DISARM_PRFLT counts from here.
        taken_off: the commander's "taken off since arming" (needs ``armed_since_s``): the
            landing disarm (COM_DISARM_LAND) is armed instead of the preflight one. A landed
            start after a takeoff counts its landed time from the first row.
    """

    ground_contact: bool = True
    maybe_landed: bool = True
    landed: bool = True
    armed_since_s: float | None = None
    taken_off: bool = False

    def __post_init__(self) -> None:
        since = self.armed_since_s
        if since is not None and not (math.isfinite(since) and since >= 0):
            raise ValueError(f"McStart.armed_since_s must be a time since boot >= 0, got {since!r}")
        if self.taken_off and self.armed_since_s is None:
            raise ValueError("McStart.taken_off needs armed_since_s (a takeoff since arming)")

    @property
    def armed_since_us(self) -> int | None:
        """``armed_since_s`` in integer microseconds (None: not armed before the first row)."""
        return None if self.armed_since_s is None else round(self.armed_since_s * 1e6)

    def check(self, t0_s: float) -> None:
        """ValueError unless the start can precede a first row at ``t0_s``."""
        if self.armed_since_s is not None and self.armed_since_s > t0_s + 1e-9:
            raise ValueError(
                f"McStart.armed_since_s {self.armed_since_s!r} is after the first row {t0_s!r}"
            )


#: PX4's boot state.
BOOT = McStart()


#: Output columns of ``fwland detect --vehicle multicopter``, in order.
MC_OUTPUT_COLUMNS = (
    "t_s",
    "ground_contact",
    "maybe_landed",
    "landed",
    "freefall",
    "ground_contact_raw",
    "maybe_landed_raw",
    "low_thrust",
    "minimal_thrust",
    "vertical_movement",
    "horizontal_movement",
    "rotational_movement",
    "in_descend",
    "close_to_ground_or_skipped",
    "hover_thrust_norm",
    "low_thrust_ceiling_norm",
    "minimal_thrust_ceiling_norm",
    "armed",
    "disarm",
)

#: One line per output column (CLI help, docs/multicopter.md).
MC_OUTPUT_DOCS: dict[str, str] = {
    "t_s": "s, as the input row",
    "ground_contact": "0/1, stage 1 (hysteresis output)",
    "maybe_landed": "0/1, stage 2",
    "landed": "0/1, stage 3 (what the commander and auto-disarm see)",
    "freefall": "0/1, free fall (specific-force norm low for 0.3 s)",
    "ground_contact_raw": "0/1, the ground-contact condition before its hysteresis",
    "maybe_landed_raw": "0/1, the maybe-landed condition before its hysteresis",
    "low_thrust": "0/1, thrust <= low-thrust ceiling (has_low_throttle)",
    "minimal_thrust": "0/1, thrust <= minimal-thrust ceiling",
    "vertical_movement": "0/1, vertical movement (incl. no fresh local position)",
    "horizontal_movement": "0/1, horizontal movement",
    "rotational_movement": "0/1, rotating (roll/pitch; <= v1.10 any axis)",
    "in_descend": "0/1, commanded descent",
    "close_to_ground_or_skipped": "0/1, valid range sensor < 1 m, or the check skipped",
    "hover_thrust_norm": "hover thrust in use (MPC_THR_HOVER or the last valid estimate)",
    "low_thrust_ceiling_norm": "MPC_THR_MIN + (hover - MPC_THR_MIN) x 0.3/0.6/LNDMC_LOW_T_THR",
    "minimal_thrust_ceiling_norm": "MPC_THR_MIN + (hover - MPC_THR_MIN) x 0.1/LNDMC_THR_RANGE, "
    "or MPC_MANTHR_MIN + 0.01 without climb-rate control",
    "armed": "0/1, the armed state the detector used (False after an auto-disarm until re-armed)",
    "disarm": "0/1, auto-disarm fires in this cycle",
}

#: The per-cycle flags of :data:`MC_OUTPUT_COLUMNS` (booleans besides the stages).
MC_FLAG_COLUMNS = MC_OUTPUT_COLUMNS[5:14]
#: The float columns.
MC_FLOAT_COLUMNS = MC_OUTPUT_COLUMNS[14:17]
#: The stage columns.
MC_STAGE_COLUMNS = ("ground_contact", "maybe_landed", "landed", "freefall")


@dataclass(frozen=True)
class McOutput:
    """One multicopter detector run; every array ``(n,)``, one per :data:`MC_OUTPUT_COLUMNS`."""

    t_s: FloatArray
    ground_contact: BoolArray
    maybe_landed: BoolArray
    landed: BoolArray
    freefall: BoolArray
    ground_contact_raw: BoolArray
    maybe_landed_raw: BoolArray
    low_thrust: BoolArray
    minimal_thrust: BoolArray
    vertical_movement: BoolArray
    horizontal_movement: BoolArray
    rotational_movement: BoolArray
    in_descend: BoolArray
    close_to_ground_or_skipped: BoolArray
    hover_thrust_norm: FloatArray
    low_thrust_ceiling_norm: FloatArray
    minimal_thrust_ceiling_norm: FloatArray
    armed: BoolArray
    disarm: BoolArray
    params: ParamSet | None = None

    def columns(self) -> dict[str, npt.NDArray[Any]]:
        """The output columns in order."""
        return {n: getattr(self, n) for n in MC_OUTPUT_COLUMNS}


@dataclass(frozen=True)
class McGridOutput:
    """Stages for many parameter points: arrays ``(n, P)``, column p = ``points[p]``.

    ``passes``: fixed-point passes the fast form needed; ``reference_points``: points it could
    not solve in :data:`fwland.detector.mc_fast.MAX_PASSES` passes and ran through the reference
    (exact either way; the property tests assert none).
    """

    points: tuple[ParamSet, ...]
    t_s: FloatArray
    ground_contact: BoolArray
    maybe_landed: BoolArray
    landed: BoolArray
    freefall: BoolArray
    armed: BoolArray
    disarm: BoolArray
    passes: int = 1
    reference_points: int = 0

    def point(self, p: int) -> dict[str, npt.NDArray[Any]]:
        """Column ``p`` as a dict of ``(n,)`` arrays."""
        names = (*MC_STAGE_COLUMNS, "armed", "disarm")
        return {k: getattr(self, k)[:, p] for k in names}
