"""Acceptance: the three bundled multicopter logs replayed through the multicopter detector.

Logs (tests/data/README.md, checked against their recorded SHA-256): a PX4 v1.15.0 SITL auto
takeoff / RTL / landing with auto-disarm, a v1.15.1 real flight in Position mode with
auto-disarm, a v1.16.1 real flight in Stabilized with an RC disarm. The detector has no
knowledge of these logs: the replay takes the profile from the log's version and every value
from the log. Every logged transition of ground_contact, maybe_landed and landed must be
reproduced within 0.3 s with no extra transition, and the auto-disarm where PX4 logged one.

Also: the start state of a log that begins in flight (the v1.15.1 log with logging started 30 s
later, tests/ulog_edit.py), degraded copies with a topic removed (the substitution is named and
its measured cost stays as stated in docs/replay.md), and an older profile forced on the SITL log
(the z_deriv fallback is what lands it in time: the test can fail).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fwland.core.params import make_params
from fwland.detector.mc_fast import run_mc_fast
from fwland.detector.mc_model import McStart
from fwland.detector.mc_reference import run_mc_reference
from fwland.logs.dispatch import replay_log
from fwland.logs.mc_compare import compare_stages
from fwland.logs.mc_files import summary_counts
from fwland.logs.mc_replay import McReplayResult
from tests.helpers import real_log
from tests.ulog_edit import drop_topics, header_start_us, start_later

SITL = "mc_quad_sitl_v1.15.0.ulg"
V1151 = "mc_quad_v1.15.1_battery_brownout.ulg"
V1161 = "mc_quad_v1.16.1.ulg"
TOL_S = 0.3

#: The logged transitions as tests/data/README.md lists them (s since log start, 2 decimals):
#: stage -> [(time, new value)], and the logged auto-disarm (None: disarmed otherwise).
LOGGED = {
    SITL: (
        {
            "ground_contact": [(16.85, 0), (27.44, 1)],
            "maybe_landed": [(16.74, 0), (27.80, 1)],
            "landed": [(16.74, 0), (28.13, 1)],
        },
        30.14,
    ),
    V1151: (
        {
            "ground_contact": [(4.36, 0), (72.39, 1)],
            "maybe_landed": [(4.35, 0), (72.74, 1)],
            "landed": [(4.35, 0), (73.07, 1)],
        },
        75.08,
    ),
    V1161: (
        {
            "ground_contact": [(5.67, 0), (6.27, 1), (6.60, 0), (90.05, 1)],
            "maybe_landed": [(5.20, 0), (90.42, 1)],
            "landed": [(5.20, 0), (90.77, 1)],
        },
        None,
    ),
}


@pytest.fixture(scope="module")
def results() -> dict[str, McReplayResult]:
    out = {}
    for name in LOGGED:
        res = replay_log(real_log(name))
        assert isinstance(res, McReplayResult), name
        out[name] = res
    return out


@pytest.mark.parametrize("name", list(LOGGED))
def test_every_logged_stage_transition_is_reproduced_within_0_3_s(
    results: dict[str, McReplayResult], name: str
) -> None:
    res = results[name]
    stages, _ = LOGGED[name]
    for stage, expected in stages.items():
        rows = [m for m in res.matches if m.stage == stage]
        logged = [(round(m.logged_s, 2), int(m.change == "0->1")) for m in rows if m.logged_s]
        assert logged == [(t, v) for t, v in expected], (name, stage)  # the log is read right
        for m in rows:
            assert m.ok and m.diff_s is not None and abs(m.diff_s) <= TOL_S, (name, m)
            assert m.cause, (name, m)
    assert not [m for m in (*res.matches, *res.disarms) if m.note == "extra"]
    assert res.agrees
    counts = summary_counts(res)
    assert counts["logged"] == counts["reproduced"] == sum(len(v) for v in stages.values())


@pytest.mark.parametrize("name", list(LOGGED))
def test_auto_disarm_is_reproduced_where_logged(
    results: dict[str, McReplayResult], name: str
) -> None:
    res = results[name]
    _, auto = LOGGED[name]
    (row,) = res.disarms
    if auto is None:  # v1.16.1: RC switch at 91.54 s; COM_DISARM_LAND 2 s would fire at ~92.8 s
        assert row.replay_s is None and row.ok and "RC switch" in row.note
        assert not res.output.disarm.any()
    else:
        assert row.logged_s is not None and round(row.logged_s, 2) == auto
        assert row.ok and row.diff_s is not None and abs(row.diff_s) <= TOL_S
        assert "COM_DISARM_LAND" in row.cause


def test_profile_rate_and_parameters_come_from_the_log(results: dict[str, McReplayResult]) -> None:
    for name, res in results.items():
        assert res.profile.name == "px4-mc-1.16", name  # v1.15.0, v1.15.1, v1.16.1
        assert res.vehicle.kind == "multicopter" and "vehicle_type" in res.vehicle.evidence
        assert res.clock.dt_us == 10_000 and "EKF2_PREDICT_US" in res.clock.reason
        origins = {p.name: p.origin for p in res.param_origins}
        assert origins["LNDMC_TRIG_TIME"] == "log" and origins["MPC_THR_HOVER"] == "log"
        assert not res.log_topics.substitutions, name  # every firmware topic is logged
    assert results[V1151].params["MPC_THR_HOVER"] == pytest.approx(0.58)
    assert results[V1161].params["MPC_LAND_SPEED"] == pytest.approx(0.6)


def test_the_causes_are_the_release_rules_the_logs_show(results: dict[str, McReplayResult]) -> None:
    """What decided each landing (docs/multicopter.md): the SITL's biased vz is cleared by the
    z_deriv fallback; the real flights' ground contact by low thrust with the hover-thrust
    estimate's 0.6 factor; the Stabilized flight's minimal thrust is MPC_MANTHR_MIN + 0.01."""

    def cause(name: str, stage: str, change: str) -> str:
        rows = [m for m in results[name].matches if m.stage == stage and m.change == change]
        return rows[-1].cause

    assert cause(SITL, "ground_contact", "0->1").startswith("no vertical movement")
    assert "|z_deriv| 0.249 vs 0.250" in cause(SITL, "ground_contact", "0->1")
    assert cause(SITL, "ground_contact", "1->0").startswith("descent commanded")
    assert "low-thrust ceiling 0.3613" in cause(V1151, "ground_contact", "0->1")
    assert "minimal-thrust ceiling 0.0900" in cause(V1161, "maybe_landed", "1->0")
    assert cause(V1161, "landed", "1->0") == "maybe landed fell (same cycle)"


def test_the_fast_form_and_the_reference_agree_on_a_real_log(
    results: dict[str, McReplayResult],
) -> None:
    res = results[V1151]
    ref = run_mc_reference(res.inputs, res.params, res.start.start)
    for name in ("ground_contact", "maybe_landed", "landed", "freefall", "disarm", "low_thrust"):
        np.testing.assert_array_equal(getattr(ref, name), getattr(res.output, name), name)


def test_an_older_profile_misses_the_sitl_landing() -> None:
    """Negative control: v1.13 has no z_deriv fallback; the SITL's vz stays biased above
    LNDMC_Z_VEL_MAX on the ground, so its ground contact comes more than 0.3 s late."""
    res = replay_log(real_log(SITL), profile="px4-mc-1.13")
    assert isinstance(res, McReplayResult) and not res.agrees
    (gc,) = [m for m in res.matches if m.stage == "ground_contact" and m.change == "0->1"]
    assert gc.diff_s is None or gc.diff_s > TOL_S
    assert any("px4-mc-1.16" in n for n in res.notes)  # the log's own profile is named


def test_a_log_that_starts_in_flight_starts_the_detector_from_the_log(tmp_path: Path) -> None:
    """The v1.15.1 log as if logging had begun 30 s after arming, in flight: the stages start
    from the logged vehicle_land_detected (all False), the commander armed and taken off
    (vehicle_status.armed_time / takeoff_time); the landing and its auto-disarm are reproduced.
    From PX4's boot state instead the first cycle is a takeoff the log never had."""
    src = real_log(V1151)
    late = start_later(src, tmp_path / "late.ulg", header_start_us(src) + 30_000_000)
    res = replay_log(late)
    assert isinstance(res, McReplayResult)
    st = res.start.start
    assert (st.ground_contact, st.maybe_landed, st.landed, st.taken_off) == (
        False, False, False, True
    )  # fmt: skip
    assert st.armed_since_s is not None and st.armed_since_s < res.inputs.t_s[0] - 29.0
    assert res.agrees and summary_counts(res)["logged"] == 3  # the three landing transitions
    (disarm,) = res.disarms
    assert disarm.ok and disarm.replay_s is not None
    booted = run_mc_fast(res.inputs, res.params, McStart())
    rows = compare_stages(
        res.reference, booted, res.t_log_s, McStart(), res.start_us, TOL_S,
        _causes_stub(),
    )  # fmt: skip
    extra = [m for m in rows if m.note == "extra"]
    assert {m.stage for m in extra} == {"ground_contact", "maybe_landed", "landed"}
    assert all(m.replay_s == pytest.approx(res.t_log_s[0]) for m in extra)


class _causes_stub:  # noqa: N801 - a stand-in with the one method compare_stages calls
    def of(self, stage: str, rise: bool, t_s: float) -> str:
        return "x"


# --- degraded logs: a topic removed ----------------------------------------------------------

#: topic removed -> (the substitution's input, its "used" text contains, expected outcome on
#: (SITL, v1.15.1, v1.16.1): True = still agrees within 0.3 s). The costs are docs/replay.md's.
DEGRADED = {
    "vehicle_thrust_setpoint": ("thrust", "vehicle_attitude_setpoint", (True, True, True)),
    "hover_thrust_estimate": ("hover thrust", "not logged", (False, False, True)),
    "trajectory_setpoint": (
        "descent setpoint", "vehicle_local_position_setpoint", (True, False, True)
    ),
    "vehicle_control_mode": ("climb-rate control", "nav_state", (True, True, True)),
    "vehicle_angular_velocity": ("body rates", "sensor_combined", (True, True, True)),
    "vehicle_acceleration": ("specific force", "sensor_combined", (True, True, True)),
    "actuator_armed": ("armed", "arming_state", (True, True, True)),
    "vehicle_local_position": ("local position", "not logged", (False, False, False)),
}  # fmt: skip


@pytest.mark.parametrize("topic", list(DEGRADED))
def test_a_removed_topic_is_substituted_and_named(tmp_path: Path, topic: str) -> None:
    what, used, outcomes = DEGRADED[topic]
    for name, agrees in zip(LOGGED, outcomes, strict=True):
        copy = drop_topics(real_log(name), tmp_path / f"{topic}_{name}", {topic})
        res = replay_log(copy)
        assert isinstance(res, McReplayResult)
        subs = [s for s in res.log_topics.substitutions if s.input == what]
        assert len(subs) == 1 and used in subs[0].used and subs[0].cost, (name, topic)
        assert res.agrees == agrees, (name, topic, [m for m in res.matches if not m.ok])


def test_without_hover_thrust_estimate_the_landing_is_late_by_the_factor(tmp_path: Path) -> None:
    """The stated cost: with MPC_THR_HOVER and the 0.3 factor the low-thrust ceiling is lower,
    so ground contact (and everything after it) comes later, here 0.3-0.4 s."""
    copy = drop_topics(real_log(V1151), tmp_path / "nohte.ulg", {"hover_thrust_estimate"})
    res = replay_log(copy)
    assert isinstance(res, McReplayResult)
    late = [m.diff_s for m in res.matches if m.change == "0->1"]
    assert all(d is not None and 0.3 < d < 0.45 for d in late), late


def test_without_vehicle_land_detected_the_commander_messages_are_the_reference(
    tmp_path: Path,
) -> None:
    copy = drop_topics(real_log(SITL), tmp_path / "novld.ulg", {"vehicle_land_detected"})
    res = replay_log(copy)
    assert isinstance(res, McReplayResult) and res.reference.source == "commander messages"
    assert [(m.stage, m.change) for m in res.matches] == [("landed", "1->0"), ("landed", "0->1")]
    assert res.agrees and "boot" in res.start.description
    assert any("commander's messages" in n for n in res.notes)


def test_without_vehicle_status_the_vehicle_comes_from_mav_type(tmp_path: Path) -> None:
    copy = drop_topics(real_log(V1161), tmp_path / "novs.ulg", {"vehicle_status"})
    res = replay_log(copy)
    assert isinstance(res, McReplayResult)
    assert res.vehicle.kind == "multicopter" and res.vehicle.evidence == "parameter MAV_TYPE = 2"
    assert "not logged: the first cycle" in res.start.description and res.agrees


def test_the_replay_is_byte_stable_and_params_are_validated(
    results: dict[str, McReplayResult],
) -> None:
    again = replay_log(real_log(V1161))
    assert isinstance(again, McReplayResult)
    assert again.matches == results[V1161].matches
    p = make_params("px4-mc-1.16", {k.name: k.value for k in again.param_origins})
    assert p == again.params


def test_the_intermediate_flags_match_the_logged_snapshots(
    results: dict[str, McReplayResult],
) -> None:
    """vehicle_land_detected also logs PX4's intermediate flags (a snapshot at each
    publication: on a stage change or every second). The replay's flags at the same instants
    agree at 85 % of the samples or more per flag and log (measured: in_descend 90-100 %, the
    misses are publications at the instant the 5 Hz-logged setpoint crosses its threshold;
    has_low_throttle 100 %), 95 % over all."""
    pairs = (("in_descend", "in_descend"), ("has_low_throttle", "low_thrust"),
             ("vertical_movement", "vertical_movement"),
             ("rotational_movement", "rotational_movement"))  # fmt: skip
    hits = total = 0
    for name, res in results.items():
        ref = res.reference
        k = np.searchsorted(res.clock.t_us, ref.t_us, side="right") - 1
        seen = k >= 0
        for logged_name, ours in pairs:
            logged = ref.flags[logged_name][seen] > 0.5
            mine = np.asarray(getattr(res.output, ours))[k[seen]]
            share = float(np.mean(logged == mine))
            assert share >= 0.85, (name, logged_name, share)
            if logged_name == "has_low_throttle":
                assert share == 1.0, name
            hits += int(np.sum(logged == mine))
            total += int(seen.sum())
    assert hits / total >= 0.95
