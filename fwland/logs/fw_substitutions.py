"""What stands in for a fixed-wing detector input the log does not hold, and what it costs.

The fixed-wing replay degrades instead of refusing (docs/replay.md, "What is read from the
log"): each stand-in or assumption is a :class:`~fwland.logs.topics.Substitution` (the
multicopter replay's vocabulary: input, what was used, what was assumed, what it costs), made
here so that the texts live in one place. :func:`fwland.logs.ulog.fixed_wing_data` collects
them into :class:`~fwland.logs.topics.LogTopics` ``substitutions``; the replay adds the ones
that depend on the profile (the attitude of px4-main, the launch state).

Timing costs are stated with the log's own logging rates where they bound the error; the costs
measured on the bundled log, each topic removed in turn, are in docs/replay.md. Pure.
"""

from __future__ import annotations

from fwland.core.profiles import Profile
from fwland.logs.topics import Substitution

#: Where a measured cost is documented.
MEASURED = "measured on the bundled log: docs/replay.md"


def _interval(rate_hz: float) -> str:
    return f"{1.0 / rate_hz:.2g} s" if rate_hz > 0 else "its logging interval"


def raw_accel() -> Substitution:
    """Specific force from ``sensor_combined`` (PX4 read ``vehicle_acceleration``)."""
    return Substitution(
        "specific force",
        "sensor_combined.accelerometer_m_s2 (vehicle_acceleration not logged)",
        "the raw accelerometer equals PX4's filtered vehicle_acceleration",
        "unfiltered (PX4 low-passes at IMU_ACCEL_CUTOFF, 30 Hz by default): vibration and "
        "shocks read larger in F_acc, so a transition LNDFW_XYACC_MAX decides can move; none "
        f"where F_acc decides nothing ({MEASURED})",
    )


def lpos_accel(rate_hz: float) -> Substitution:
    """Specific force from the estimator's NED acceleration (neither IMU topic logged)."""
    return Substitution(
        "specific force",
        f"vehicle_local_position.ax/ay/az at {rate_hz:.3g} Hz (neither vehicle_acceleration "
        "nor sensor_combined logged)",
        "the estimator's NED acceleration, unrotated, as the specific force (x, y as logged; "
        "z - g): no gravity in x/y",
        "F_acc sees kinematic, not body specific force: a tilted vehicle at rest reads 0 "
        "instead of g sin(tilt), a turn its centripetal g tan(bank) instead of about 0; each "
        f"{rate_hz:.3g} Hz sample is held for {_interval(rate_hz)}, so vibration is not seen "
        "but a one-sample spike charges F_acc fully: F_acc can read lower or higher, and a "
        f"transition it decides moves by a logging interval or more ({MEASURED})",
    )


def raw_gyro() -> Substitution:
    """Body rates from ``sensor_combined`` (PX4 read ``vehicle_angular_velocity``)."""
    return Substitution(
        "body rates",
        "sensor_combined.gyro_rad (vehicle_angular_velocity not logged)",
        "the raw gyro equals PX4's filtered vehicle_angular_velocity",
        "unfiltered: F_rot reads vibration as rotation; it matters only for the rotation "
        "check (px4-1.18, px4-main, when airspeed and ground speed are both invalid)",
    )


def no_gyro(profile: Profile) -> Substitution:
    """No angular velocity at all: PX4's detector without data keeps a zero vector."""
    if profile.rotation_check:
        cost = (
            "F_rot stays 0, so the rotation check (only when airspeed and ground speed are both "
            "invalid) never holds 'flying': with both invalid a landing can come earlier"
        )
    else:
        cost = f"none: {profile.name} has no rotation check"
    return Substitution(
        "body rates",
        "not logged (neither vehicle_angular_velocity nor sensor_combined)",
        "0 rad/s, as PX4's land detector without a vehicle_angular_velocity message (it sets "
        "its angular velocity only on an update and starts from zero: "
        "src/modules/land_detector/LandDetector.cpp @4e408b23)",
        cost,
    )


def raw_airspeed() -> Substitution:
    """Airspeed from the sensor topic (PX4 read ``airspeed_validated``)."""
    return Substitution(
        "airspeed",
        "airspeed.true_airspeed_m_s (airspeed_validated not logged)",
        "the sensor's airspeed equals the selector's validated one, from a physical sensor",
        "the selector's failure checks (an airspeed declared invalid in flight) are not seen",
    )


def no_airspeed(profile: Profile) -> Substitution:
    """No airspeed topic at all: PX4's path without a sensor, flagged as an assumption."""
    if profile.airspeed_validity:
        factor = profile.invalid_airspeed_vxy_factor
        path = "airspeed invalid every cycle, F_as reset to 0" + (
            f" and LNDFW_VEL_XY_MAX x{factor:g}" if factor != 1.0 else ""
        )
    else:  # px4-1.8 filters whatever the (zero-initialised, never updated) struct holds
        path = "airspeed 0 every cycle (this release filters the never-updated, zero airspeed)"
    return Substitution(
        "airspeed",
        "not logged (no airspeed_validated or airspeed topic)",
        f"no airspeed sensor: {path} (PX4's path without a sensor)",
        "an assumption: a log without the topic may come from a vehicle that had a sensor "
        "(its logging profile did not record it); then PX4's F_as kept it 'flying' above "
        "LNDFW_AIRSPD_MAX, while the replay's transitions follow ground speed and "
        f"acceleration alone ({MEASURED})",
    )


def armed_from_status() -> Substitution:
    """Armed from ``vehicle_status`` (PX4 read ``actuator_armed``)."""
    return Substitution(
        "armed",
        "vehicle_status.arming_state (actuator_armed not logged)",
        "armed while arming_state is ARMED",
        "none expected (both are the commander's state)",
    )


def no_armed() -> Substitution:
    """Neither ``actuator_armed`` nor ``vehicle_status``."""
    return Substitution(
        "armed", "not logged", "armed throughout", "disarms and re-arms are not seen"
    )


def reference_from_messages() -> Substitution:
    """PX4's landed state from the commander's messages (no ``vehicle_land_detected``)."""
    return Substitution(
        "logged landed state",
        "the commander's messages 'Takeoff detected', 'Landing detected', 'Disarmed by "
        "landing' (vehicle_land_detected not logged)",
        "landed changes at the message times; a 'Disarmed by landing' with no 'Landing "
        "detected' since the takeoff means landed from COM_DISARM_LAND before it",
        "the commander sends the message on its next cycle after vehicle_land_detected "
        f"changed, a few ms later ({MEASURED}); only the landed state is known",
    )


def no_attitude_main(rate_hz: float) -> Substitution:
    """px4-main without ``vehicle_attitude``: its earth-frame F_acc from the estimator."""
    return Substitution(
        "attitude (px4-main's earth-frame F_acc)",
        f"vehicle_local_position.ax/ay at {rate_hz:.3g} Hz (vehicle_attitude not logged)",
        "the estimator's NED acceleration is the rotated, gravity-compensated specific force "
        "(identity attitude: rotate nothing)",
        f"the estimator's acceleration is logged at {rate_hz:.3g} Hz and held: vibration is "
        "not seen, a one-sample spike lasts a logging interval; a transition F_acc decides "
        f"moves by {_interval(rate_hz)} or more",
    )


def no_launch_status() -> Substitution:
    """FW_LAUN_DETCN_ON = 1 without ``launch_detection_status``."""
    return Substitution(
        "launch detection state",
        "not logged (launch_detection_status; FW_LAUN_DETCN_ON = 1)",
        "launch_waiting = 0: the launch clamp is not reconstructed",
        "while the plane waited for its launch PX4 held 'landed'; the replay can take off "
        "before the throw (handling in the hand, a catapult's tension)",
    )
