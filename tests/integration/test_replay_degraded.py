"""The fixed-wing replay degrades instead of refusing (docs/replay.md): each topic removed from the
bundled PX4 v1.11.3 log in turn (tests/ulog_edit.py, on the binary), what stands in, and what it
costs against the full replay, measured.

At the log's own parameters the one logged transition, the takeoff at 52.485 s, is decided by
F_xy (ground speed), so removing the acceleration, the rates or the airspeed does not move it;
each cost is therefore also measured at a setting where the substituted input decides.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fwland.logs import replay_files
from fwland.logs.dispatch import replay_log
from fwland.logs.replay import ReplayResult
from tests.helpers import real_log
from tests.ulog_edit import drop_topics

LOG = real_log()
#: What each copy lacks.
REMOVED: dict[str, set[str]] = {
    "acceleration": {"sensor_combined"},  # the log has no vehicle_acceleration
    "angular_velocity": {"vehicle_angular_velocity"},
    "imu": {"sensor_combined", "vehicle_angular_velocity"},
    "airspeed": {"airspeed_validated", "airspeed"},
    "airspeed_validated": {"airspeed_validated"},
    "land_detected": {"vehicle_land_detected"},
    "actuator_armed": {"actuator_armed"},
}
#: The substitutions each copy must name (input: first word of what stood in).
EXPECTED: dict[str, list[tuple[str, str]]] = {
    "full": [("specific force", "sensor_combined.accelerometer_m_s2")],
    "acceleration": [("specific force", "vehicle_local_position.ax/ay/az")],
    "angular_velocity": [
        ("specific force", "sensor_combined.accelerometer_m_s2"),
        ("body rates", "sensor_combined.gyro_rad"),
    ],
    "imu": [("specific force", "vehicle_local_position.ax/ay/az"), ("body rates", "not")],
    "airspeed": [("specific force", "sensor_combined.accelerometer_m_s2"), ("airspeed", "not")],
    "airspeed_validated": [
        ("specific force", "sensor_combined.accelerometer_m_s2"),
        ("airspeed", "airspeed.true_airspeed_m_s"),
    ],
    "land_detected": [
        ("specific force", "sensor_combined.accelerometer_m_s2"),
        ("logged landed state", "the"),
    ],
    "actuator_armed": [
        ("specific force", "sensor_combined.accelerometer_m_s2"),
        ("armed", "vehicle_status.arming_state"),
    ],
}


@pytest.fixture(scope="module")
def copies(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("degraded")
    paths = {"full": LOG}
    for name, topics in REMOVED.items():
        paths[name] = drop_topics(LOG, out / f"no_{name}.ulg", topics)
    return paths


def fw(path: Path, **options: object) -> ReplayResult:
    res = replay_log(path, **options)  # type: ignore[arg-type]
    assert isinstance(res, ReplayResult)
    return res


def takeoff(res: ReplayResult) -> tuple[float, str]:
    (m,) = [m for m in res.matches if m.kind == "takeoff" and m.logged_s is not None]
    assert m.replay_s is not None
    return m.replay_s, m.cause


@pytest.mark.parametrize("name", list(EXPECTED))
def test_each_removed_topic_is_named_and_the_takeoff_still_agrees(
    name: str, copies: dict[str, Path]
) -> None:
    """Every copy replays (none is refused), names what stood in, in the printed summary and in
    replay.json, and reproduces the logged takeoff at exactly the full replay's time: on this
    flight F_xy decides the takeoff, and none of the removed topics feeds it."""
    full, res = fw(copies["full"]), fw(copies[name])
    got = [(s.input, s.used.split(" ")[0]) for s in res.substitutions]
    assert got == EXPECTED[name]
    assert res.agrees
    t_full, _ = takeoff(full)
    t, cause = takeoff(res)
    assert t == t_full and cause.startswith("F_xy")
    text = replay_files.format_report(res)
    assert text.count("\nassumed:  ") == len(EXPECTED[name])
    doc = json.loads(replay_files.json_text(res))
    assert [s["input"] for s in doc["substitutions"]] == [i for i, _ in EXPECTED[name]]
    assert all(s["cost"] for s in doc["substitutions"])


def test_without_vehicle_land_detected_the_commanders_message_is_a_few_ms_late(
    copies: dict[str, Path],
) -> None:
    """The reference moves from vehicle_land_detected's publication (52.4851 s) to the
    commander's "Takeoff detected" (52.4880 s): +2.9 ms, the commander's next cycle."""
    full, res = fw(copies["full"]), fw(copies["land_detected"])
    assert res.log.reference.source == "commander messages"
    (lg_full,) = full.log.reference.transitions
    (lg,) = res.log.reference.transitions
    assert lg.kind == lg_full.kind == "takeoff"
    assert lg.t_s - lg_full.t_s == pytest.approx(0.0029, abs=0.0005)


def test_the_airspeed_assumption_costs_time_where_airspeed_decides(
    copies: dict[str, Path],
) -> None:
    """With LNDFW_VEL_XY_MAX = 10 the airspeed decides the takeoff (F_as at 54.03 s); without
    the airspeed topic the replay assumes no sensor and the ground speed decides, 0.71 s
    later. Under px4-1.18's rule (ground-speed threshold x0.7 without airspeed) the same
    assumption makes the log's own takeoff 0.94 s early, outside the tolerance."""
    setting = {"LNDFW_VEL_XY_MAX": 10.0}
    t_full, c_full = takeoff(fw(copies["full"], overrides=setting))
    t_none, c_none = takeoff(fw(copies["airspeed"], overrides=setting))
    assert c_full.split(";")[-1].strip().startswith("F_as")
    assert c_none.split(";")[-1].strip().startswith("F_xy")
    assert t_none - t_full == pytest.approx(0.71, abs=0.02)
    t118, _ = takeoff(fw(copies["full"], profile="px4-1.18"))
    res = fw(copies["airspeed"], profile="px4-1.18")
    t118_none, _cause = takeoff(res)
    assert t118_none - t118 == pytest.approx(-0.94, abs=0.02) and not res.agrees
    assert "x0.7" in res.substitutions[-1].assumed


def test_the_estimators_acceleration_changes_f_acc_where_it_decides(
    copies: dict[str, Path],
) -> None:
    """F_acc from the estimator's NED acceleration (10 Hz, held) against the raw 200 Hz
    accelerometer: on the ground (first 48 s) its p95 rises from 1.82 to 2.06 m/s^2 and its
    maximum from 4.3 to 7.6 m/s^2 (a held 10 Hz spike charges the filter fully). Where F_acc
    decides (LNDFW_XYACC_MAX = 2 with the speed checks out of the way) the first takeoff,
    during taxi, moves 0.50 s earlier."""
    full, ned = fw(copies["full"]), fw(copies["acceleration"])
    np.testing.assert_array_equal(full.output.t_s, ned.output.t_s)
    ground = full.output.t_s < 48.0
    fa_full = np.asarray(full.output.f_accel_m_s2)[ground]
    fa_ned = np.asarray(ned.output.f_accel_m_s2)[ground]
    assert np.percentile(fa_full, 95) == pytest.approx(1.82, abs=0.02)
    assert np.percentile(fa_ned, 95) == pytest.approx(2.06, abs=0.02)
    assert fa_full.max() == pytest.approx(4.34, abs=0.02)
    assert fa_ned.max() == pytest.approx(7.64, abs=0.02)
    setting = {"LNDFW_XYACC_MAX": 2.0, "LNDFW_VEL_XY_MAX": 10.0, "LNDFW_AIRSPD_MAX": 20.0}
    first = [
        min(m.replay_s for m in fw(copies[k], overrides=setting).matches if m.replay_s)
        for k in ("full", "acceleration")
    ]
    assert first[1] - first[0] == pytest.approx(-0.50, abs=0.02)


def test_without_any_angular_velocity_the_rates_are_zero_and_cost_nothing_here(
    copies: dict[str, Path],
) -> None:
    """Rates unknown: 0, as PX4's detector without a vehicle_angular_velocity message. px4-1.11
    has no rotation check; under px4-1.18 it applies only when airspeed and ground speed are
    both invalid, never the case in this log (v_xy_valid is 1 throughout): no cost. The raw
    gyro instead of the filtered one moves F_rot's maximum by 0.2 %."""
    for profile in ("auto", "px4-1.18"):
        full, none = fw(copies["full"], profile=profile), fw(copies["imu"], profile=profile)
        assert (np.asarray(none.output.f_rot_rad_s) == 0.0).all()
        assert [(t.t_s, t.landed) for t in full.transitions] == [
            (t.t_s, t.landed) for t in none.transitions
        ]
    subs = fw(copies["imu"], profile="px4-1.18").substitutions
    assert "never holds 'flying'" in next(s for s in subs if s.input == "body rates").cost
    assert "no rotation check" in fw(copies["imu"]).substitutions[-1].cost
    raw = fw(copies["angular_velocity"], profile="px4-1.18")
    f_raw = float(np.max(raw.output.f_rot_rad_s))
    f_full = float(np.max(fw(copies["full"], profile="px4-1.18").output.f_rot_rad_s))
    assert f_raw == pytest.approx(f_full, rel=0.01)


def test_px4_main_on_the_estimators_acceleration_rotates_nothing(copies: dict[str, Path]) -> None:
    """px4-main's F_acc rotates the specific force into the earth frame and adds gravity back;
    the estimator's NED acceleration is already that, so the replay gives it the identity
    attitude: px4-main's F_acc then equals px4-1.18's on the same input, bit for bit."""
    main = fw(copies["acceleration"], profile="px4-main")
    old = fw(copies["acceleration"], profile="px4-1.18")
    np.testing.assert_array_equal(main.output.f_accel_m_s2, old.output.f_accel_m_s2)
    assert main.agrees and old.agrees


def test_everything_removed_at_once_still_replays(copies: dict[str, Path], tmp_path: Path) -> None:
    """Acceleration, rates, airspeed and vehicle_land_detected all missing: four substitutions,
    and the takeoff still agrees with the commander's message."""
    p = drop_topics(LOG, tmp_path / "bare.ulg", set().union(*REMOVED.values()) - {"actuator_armed"})
    res = fw(p)
    assert [s.input for s in res.substitutions] == [
        "specific force", "logged landed state", "airspeed", "body rates"
    ]  # fmt: skip
    assert res.agrees and takeoff(res)[0] == takeoff(fw(copies["full"]))[0]
