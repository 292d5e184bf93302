"""fwland.logs: which vehicle flew a log, the multicopter topic mapping and its substitutions
(at the table level, without a log file), the cycle table's holds (the setpoint PX4 reads only
when a new message arrives, the armed input after a logged auto-disarm), the start state, and
the dispatch of ``fwland replay``. VTOL replays edit a bundled log's vehicle_status."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fwland.core.errors import FwlandError, InputFileError
from fwland.core.profiles_mc import MC_PROFILES
from fwland.logs import dispatch, mc_cycles, mc_logged, mc_topics
from fwland.logs.mc_replay import McReplayResult
from fwland.logs.replay import ReplayResult
from fwland.logs.vehicle import VehicleKind, classify
from tests.helpers import real_log
from tests.ulog_edit import header_start_us, set_field

T0 = 100_000_000  # us since boot


def table(n: int = 11, dt_us: int = 100_000, t0: int = T0, **fields: Any) -> dict[str, Any]:
    t = t0 + np.arange(n, dtype=np.int64) * dt_us
    return {"timestamp": t, **{k: np.broadcast_to(np.asarray(v), (n,)) for k, v in fields.items()}}


def quad_tables(**drop: bool) -> dict[tuple[str, int], dict[str, Any]]:
    """A 1 s v1.14+ quadcopter log at rest (10 Hz local position, 50 Hz thrust and rates)."""
    zeros = {f"xyz[{i}]": 0.0 for i in range(3)}
    t = {
        ("vehicle_thrust_setpoint", 0): table(51, 20_000, **{**zeros, "xyz[2]": -0.1}),
        ("vehicle_local_position", 0): table(
            vx=0.0, vy=0.0, vz=0.0, z_deriv=0.0, v_xy_valid=1, v_z_valid=1, xy_valid=1,
            z_valid=1, dist_bottom=0.1, dist_bottom_valid=1, dist_bottom_sensor_bitfield=0,
        ),
        ("vehicle_angular_velocity", 0): table(51, 20_000, **zeros),
        ("vehicle_acceleration", 0): table(51, 20_000, **{**zeros, "xyz[2]": -9.8}),
        ("actuator_armed", 0): table(3, 500_000, armed=1),
        ("vehicle_control_mode", 0): table(3, 500_000, flag_control_climb_rate_enabled=1),
        ("trajectory_setpoint", 0): table(6, 200_000, **{"velocity[2]": 0.5}),
        ("hover_thrust_estimate", 0): table(hover_thrust=0.45, valid=1),
    }  # fmt: skip
    return {k: v for k, v in t.items() if not drop.get(k[0], False)}


# --- the vehicle --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("tables", "params", "kind", "evidence"),
    [
        ({("vehicle_status", 0): table(3, is_vtol=1, vehicle_type=1)}, {}, "VTOL", "is_vtol"),
        ({("vehicle_status", 0): table(3, vehicle_type=1)}, {}, "multicopter", "vehicle_type = 1"),
        ({("vehicle_status", 0): table(3, vehicle_type=2)}, {}, "fixed wing", "vehicle_type"),
        ({("vehicle_status", 0): table(3, is_rotary_wing=1)}, {}, "multicopter", "is_rotary"),
        ({}, {"MAV_TYPE": 22}, "VTOL", "MAV_TYPE = 22"),
        ({}, {"MAV_TYPE": 13}, "multicopter", "MAV_TYPE = 13"),
        ({}, {"VT_TYPE": 2}, "VTOL", "VT_TYPE"),
        ({}, {"SYS_AUTOSTART": 13000}, "VTOL", "13000-13999"),
        ({}, {"SYS_AUTOSTART": 4001}, "multicopter", "4000-12999"),
        ({}, {"SYS_AUTOSTART": 2100}, "fixed wing", "2000-2499"),
        ({}, {"SYS_AUTOSTART": 50000}, "rover", "50000"),
        ({}, {}, "unknown", "no vehicle_status"),
    ],
)
def test_the_vehicle_is_read_from_the_strongest_evidence(
    tables: Any, params: dict[str, float], kind: str, evidence: str
) -> None:
    v = classify(tables, params)
    assert v.kind == kind and evidence in v.evidence


def test_sitl_airframe_numbers_are_not_evidence() -> None:
    # PX4 SITL 4004 is a Gazebo standard VTOL, not a quadrotor
    assert classify({}, {"SYS_AUTOSTART": 4004}, sitl=True).kind == "unknown"
    assert VehicleKind("VTOL", "x").detector == "multicopter"
    assert VehicleKind("rover", "x").detector is None


def test_the_bundled_logs_are_listed_with_their_vehicle() -> None:
    kinds = {n: dispatch.log_vehicle(real_log(n)).kind for n in (
        "fw_f16_v1.11.3_takeoff.ulg", "mc_quad_sitl_v1.15.0.ulg", "mc_quad_v1.16.1.ulg",
    )}  # fmt: skip
    assert kinds == {
        "fw_f16_v1.11.3_takeoff.ulg": "fixed wing",
        "mc_quad_sitl_v1.15.0.ulg": "multicopter",
        "mc_quad_v1.16.1.ulg": "multicopter",
    }


def test_dispatch_refuses_contradictions_and_uses_vehicle_only_when_unknown() -> None:
    quad = VehicleKind("multicopter", "MAV_TYPE = 2")
    unknown = VehicleKind("unknown", "nothing")
    assert dispatch.detector_for(quad, "auto", "auto") == "multicopter"
    assert dispatch.detector_for(unknown, "auto", "auto") == "fixed-wing"
    assert dispatch.detector_for(unknown, "multicopter", "auto") == "multicopter"
    assert dispatch.detector_for(unknown, "auto", "px4-mc-1.16") == "multicopter"
    with pytest.raises(FwlandError, match="PX4 runs the multicopter land detector on it"):
        dispatch.detector_for(quad, "fixed-wing", "auto")
    with pytest.raises(FwlandError, match="not the multicopter one"):
        dispatch.detector_for(VehicleKind("fixed wing", "x"), "auto", "px4-mc-1.16")
    with pytest.raises(InputFileError, match="rover"):
        dispatch.detector_for(VehicleKind("rover", "x"), "auto", "auto")


def test_replay_log_returns_the_fixed_wing_replay_for_a_fixed_wing() -> None:
    res = dispatch.replay_log(real_log())
    assert isinstance(res, ReplayResult) and res.agrees


# --- the topic mapping ------------------------------------------------------------------------


def test_a_complete_v1_16_log_needs_no_substitution() -> None:
    tp = mc_topics.mc_topics(quad_tables(), "px4-mc-1.16", {})
    assert tp.substitutions == ()
    assert tp.thrust.source == "-vehicle_thrust_setpoint.xyz[2]"
    np.testing.assert_allclose(tp.thrust.values["thrust"], 0.1)
    assert tp.setpoint is not None and tp.setpoint.source == "trajectory_setpoint.velocity[2]"


def test_the_release_decides_which_topic_is_the_firmwares() -> None:
    t = quad_tables(vehicle_thrust_setpoint=True)
    t[("actuator_controls_0", 0)] = table(51, 20_000, **{"control[3]": 0.2})
    assert mc_topics.mc_topics(t, "px4-mc-1.13", {}).substitutions == ()  # <= v1.13: its own
    subs = mc_topics.mc_topics(t, "px4-mc-1.16", {}).substitutions
    assert [s.input for s in subs] == ["thrust"] and "actuator_controls_0" in subs[0].used
    old = quad_tables(trajectory_setpoint=True)
    old[("vehicle_local_position_setpoint", 0)] = table(vz=0.4)
    sp = mc_topics.mc_topics(old, "px4-mc-1.11", {}).setpoint  # v1.11 reads this one
    assert sp is not None and sp.source == "vehicle_local_position_setpoint.vz"


@pytest.mark.parametrize(
    ("drop", "what", "used"),
    [
        ("vehicle_thrust_setpoint", "thrust", "vehicle_attitude_setpoint"),
        ("hover_thrust_estimate", "hover thrust", "not logged"),
        ("trajectory_setpoint", "descent setpoint", "not logged"),
        ("vehicle_control_mode", "climb-rate control", "not logged"),
        ("vehicle_angular_velocity", "body rates", "not logged"),
        ("vehicle_acceleration", "specific force", "not logged"),
        ("actuator_armed", "armed", "not logged"),
        ("vehicle_local_position", "local position", "not logged"),
    ],
)
def test_every_missing_input_is_named_with_what_was_assumed(
    drop: str, what: str, used: str
) -> None:
    t = quad_tables(**{drop: True})
    if drop == "vehicle_thrust_setpoint":
        t[("vehicle_attitude_setpoint", 0)] = table(**{"thrust_body[2]": -0.3})
    tp = mc_topics.mc_topics(t, "px4-mc-1.16", {})
    (sub,) = tp.substitutions
    assert sub.input == what and used in sub.used and sub.assumed and sub.cost
    inputs, _ = mc_cycles.cycle_table(tp, mc_cycles.cycle_clock(tp, 10_000, "test"))
    assert inputs.n > 50  # the replay still runs


def test_no_thrust_at_all_is_a_clear_error() -> None:
    with pytest.raises(InputFileError, match="no collective thrust"):
        mc_topics.mc_topics(quad_tables(vehicle_thrust_setpoint=True), "px4-mc-1.16", {})


def test_range_sensor_presence_comes_from_the_bitfield_not_dist_bottom_valid() -> None:
    tp = mc_topics.mc_topics(quad_tables(), "px4-mc-1.16", {})
    inputs, _ = mc_cycles.cycle_table(tp, mc_cycles.cycle_clock(tp, 10_000, "test"))
    assert inputs.dist_bottom_valid.all() and not inputs.range_sensor.any()
    t = quad_tables()
    del t[("vehicle_local_position", 0)]["dist_bottom_sensor_bitfield"]
    t[("distance_sensor", 0)] = table(current_distance=0.1)
    tp = mc_topics.mc_topics(t, "px4-mc-1.16", {})
    assert [s.input for s in tp.substitutions] == ["range sensor"]
    assert tp.lpos is not None and tp.lpos.values["range_sensor"].all()


# --- the cycle table ----------------------------------------------------------------------------


def test_the_clock_starts_once_every_input_was_logged_and_holds_at_100_hz() -> None:
    t = quad_tables()
    t[("vehicle_angular_velocity", 0)] = table(51, 20_000, T0 + 33_000, **{
        f"xyz[{i}]": 0.0 for i in range(3)
    })  # fmt: skip
    tp = mc_topics.mc_topics(t, "px4-mc-1.16", {})
    clock = mc_cycles.cycle_clock(tp, 10_000, "test")
    assert clock.t_us[0] == T0 + 40_000  # first cycle after the late gyro, on the lpos grid
    assert np.all(np.diff(clock.t_us) == 10_000) and clock.rate_hz == 100.0
    inputs, _ = mc_cycles.cycle_table(tp, clock)
    assert inputs.t_s[0] == pytest.approx((T0 + 40_000) / 1e6)  # time since boot
    assert np.all(inputs.lpos_age_s == 0.0)  # 10 Hz local position is never stale
    np.testing.assert_allclose(inputs.hte_age_s[:6], [0.04, 0.05, 0.06, 0.07, 0.08, 0.09])


def test_the_setpoint_is_not_reread_when_climb_rate_control_returns() -> None:
    """PX4 reads trajectory_setpoint only while climb-rate control is on; back on, the message
    it read before is not read again: in_descend stays False until a new one arrives."""
    t_us = T0 + np.arange(100, dtype=np.int64) * 10_000
    climb = np.ones(100, bool)
    climb[20:40] = False
    sp = mc_topics.Series("sp", np.array([T0, T0 + 150_000, T0 + 450_000]), {"vz": np.array([
        0.5, 0.6, 0.7
    ])})  # fmt: skip
    vz = mc_cycles._setpoint_read(sp, t_us, climb)
    assert np.all(vz[:20] == np.where(t_us[:20] >= T0 + 150_000, 0.6, 0.5))
    assert np.all(np.isnan(vz[40:45]))  # back on at 0.40 s: the 0.15 s message was read
    assert np.all(vz[45:] == 0.7)  # a new message at 0.45 s
    sp2 = mc_topics.Series("sp", np.array([T0, T0 + 300_000]), {"vz": np.array([0.5, 0.9])})
    vz2 = mc_cycles._setpoint_read(sp2, t_us, climb)
    assert np.all(vz2[40:] == 0.9)  # published while off: read at once when back on


def test_the_armed_input_stays_armed_after_a_logged_auto_disarm() -> None:
    armed = mc_topics.Series(
        "a", np.array([T0, T0 + 1_000_000, T0 + 8_000_000]), {"armed": np.array([1, 0, 1])}
    )
    t_us = T0 + np.arange(0, 10_000_000, 100_000, dtype=np.int64)
    plain = mc_cycles._armed_input(armed, t_us, ())
    kept = mc_cycles._armed_input(armed, t_us, (T0 + 1_000_000,))
    assert not plain[10:80].any() and plain[80:].all()
    window = round(mc_cycles.AUTO_DISARM_WINDOW_S * 10)
    assert kept[: 10 + window].all() and not kept[10 + window : 80].any() and kept[80:].all()


def test_the_start_state_is_read_from_vehicle_land_detected_and_vehicle_status() -> None:
    t = quad_tables()
    t[("vehicle_land_detected", 0)] = table(
        2, 50_000, T0 - 100_000, ground_contact=0, maybe_landed=0, landed=0, freefall=0
    )
    t[("vehicle_status", 0)] = table(
        2, 500_000, armed_time=T0 - 20_000_000, takeoff_time=T0 - 10_000_000, vehicle_type=1
    )
    tp = mc_topics.mc_topics(t, "px4-mc-1.16", {})
    ref = mc_logged.mc_reference(t, T0, (), tp.armed)
    inputs, _ = mc_cycles.cycle_table(tp, mc_cycles.cycle_clock(tp, 10_000, "test"))
    st = mc_cycles.start_state(tp, ref, inputs, T0)
    assert (st.start.ground_contact, st.start.maybe_landed, st.start.landed) == (False,) * 3
    assert st.start.armed_since_s == pytest.approx((T0 - 20_000_000) / 1e6)
    assert st.start.taken_off and "takeoff_time" in st.description
    t[("vehicle_status", 0)]["takeoff_time"] = np.zeros(2, np.int64)  # no takeoff yet
    st2 = mc_cycles.start_state(mc_topics.mc_topics(t, "px4-mc-1.16", {}), ref, inputs, T0)
    assert not st2.start.taken_off


# --- VTOL (a bundled quad's vehicle_status edited) ------------------------------------------


def _vtol(tmp_path: Path, fw_from_s: float, fw_to_s: float) -> Path:
    src = real_log("mc_quad_v1.15.1_battery_brownout.ulg")
    t0 = header_start_us(src)
    out = set_field(src, tmp_path / "vtol.ulg", "vehicle_status", {"is_vtol": 1}, 0, 2**62)
    return set_field(
        out, out, "vehicle_status", {"vehicle_type": 2},
        t0 + round(fw_from_s * 1e6), t0 + round(fw_to_s * 1e6),
    )  # fmt: skip


def test_a_vtol_runs_the_multicopter_stages_only_in_hover(tmp_path: Path) -> None:
    res = dispatch.replay_log(_vtol(tmp_path, 10.0, 65.0))  # fixed-wing flight mid-flight
    assert isinstance(res, McReplayResult)
    assert res.vehicle.kind == "VTOL" and res.log_topics.vtol
    fw = ~np.asarray(res.inputs.rotary_wing)
    assert fw.any() and 10.0 <= res.t_log_s[fw][0] < 10.6 and res.t_log_s[fw][-1] < 65.6
    assert not res.output.maybe_landed[fw].any() and not res.output.freefall[fw].any()
    assert res.agrees  # the landing is in hover: unchanged
    assert any(n.startswith("VTOL: multicopter stages only in hover") for n in res.notes)


def test_a_vtol_in_fixed_wing_mode_at_touchdown_is_not_landed(tmp_path: Path) -> None:
    res = dispatch.replay_log(_vtol(tmp_path, 60.0, 73.5))  # "fixed wing" until after touchdown
    assert isinstance(res, McReplayResult) and not res.agrees
    (ml,) = [m for m in res.matches if m.stage == "maybe_landed" and m.change == "0->1"]
    assert ml.replay_s is not None and ml.replay_s > 73.5 and "hover" in ml.cause
    (gc,) = [m for m in res.matches if m.stage == "ground_contact" and m.change == "0->1"]
    assert gc.ok  # ground contact is the multicopter logic in both modes


def test_mc_profiles_are_refused_for_a_fixed_wing_log() -> None:
    with pytest.raises(FwlandError, match="not the multicopter one"):
        dispatch.replay_log(real_log(), profile=next(iter(MC_PROFILES)))


def test_a_vtol_without_its_flight_mode_is_named() -> None:
    t = quad_tables()
    t[("vehicle_status", 0)] = table(3, arming_state=2)  # no vehicle_type / is_rotary_wing
    tp = mc_topics.mc_topics(t, "px4-mc-1.16", {}, vtol=True)
    assert [s.input for s in tp.substitutions] == ["VTOL flight mode"] and not tp.vtol
    t[("vehicle_status", 0)] = table(3, vehicle_type=np.array([1, 2, 1]))
    tp = mc_topics.mc_topics(t, "px4-mc-1.16", {}, vtol=True)
    assert tp.vtol and tp.substitutions == ()
    inputs, _ = mc_cycles.cycle_table(tp, mc_cycles.cycle_clock(tp, 10_000, "test"))
    fw = ~np.asarray(inputs.rotary_wing)
    t_ms = np.round((inputs.t_s * 1e6 - T0) / 1000)
    assert fw.any() and t_ms[fw][0] == 100 and t_ms[fw][-1] == 190  # vehicle_type 2 at 0.1 s
    plain = mc_topics.mc_topics(t, "px4-mc-1.16", {})  # a multicopter: no VTOL rule
    assert not plain.vtol
