"""The runway takeoff's truth: lift-off, the runway clamp and failures (no JSBSim)."""

from __future__ import annotations

import math

import numpy as np

from fwland.sim.pilot import GAINS
from fwland.sim.pilot_modes import RunwayTakeoffPilot
from fwland.sim.plans import Plan
from fwland.sim.record import _runway_times
from fwland.sim.session import InitialState


def _plan(t_clamp_off_s: float) -> Plan:
    pilot = RunwayTakeoffPilot(
        GAINS["aerosonde"],
        0.01,
        heading_rad=0.0,
        t_start_s=5.0,
        ramp_time_s=2.0,
        rotation_airspeed_m_s=17.0,
        clearance_height_m=10.0,
        cruise_speed_m_s=25.0,
        max_throttle=1.0,
        climb_pitch_rad=0.15,
    )
    pilot.t_clamp_off_s = t_clamp_off_s
    init = InitialState(0.0, 0.0, 0.3, (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
    return Plan(init, pilot, 30.0, math.inf, t_throw_s=5.0)


def test_a_hop_in_the_roll_is_not_the_lift_off() -> None:
    t = np.arange(0, 20, 0.01)
    on_ground = t < 10.0
    on_ground |= (t >= 10.2) & (t < 10.3)  # a gust lifts it for 0.2 s, then it lifts off for good
    t0, t_lift, clamp, failed = _runway_times(_plan(9.5), t, on_ground)
    assert t0 == 5.0 and t_lift == 10.3 and not failed
    assert (
        clamp[(t >= 5.0) & (t < 9.5)].all()
        and not clamp[t < 5.0].any()
        and not clamp[t >= 9.5].any()
    )


def test_a_takeoff_that_never_lifts_off_failed() -> None:
    t = np.arange(0, 20, 0.01)
    _, t_lift, clamp, failed = _runway_times(_plan(math.nan), t, np.ones(t.size, dtype=bool))
    assert math.isnan(t_lift) and failed
    assert clamp[t >= 5.0].all()  # never reached the rotation airspeed: clamped to the end
