"""Hand-launch scenario suite (issue 5, "What it must show"), per hand-launched airframe.

- PX4 defaults: a nominal throw is detected as takeoff within 1 s of release and the vehicle is
  never counted as landed in the air afterwards.
- LNDFW_VELI_MAX at its minimum: handling in the hand (launch detection off, so no clamp)
  produces a premature takeoff that the metrics flag.
- A throw too weak to fly is reported as ``failed_launch``, not as a detector error.
"""

from __future__ import annotations

import pytest

from fwland.core.params import make_params, param_specs
from fwland.sensing.config import SensorConfig
from fwland.sim.airframes import AIRFRAMES
from fwland.sim.scenarios import nominal_draw
from fwland.sim.simulator import simulate
from fwland.study.worker import evaluate_trace

pytestmark = pytest.mark.jsbsim

HAND = [name for name, af in AIRFRAMES.items() if af.launch == "hand"]
PROFILE = "px4-1.18"


def _metrics(airframe: str, points: list, **overrides: object):  # type: ignore[no-untyped-def]
    trace = simulate(nominal_draw(airframe, "hand_launch", **overrides))  # type: ignore[arg-type]
    m = evaluate_trace(
        trace, points, sensor=SensorConfig(), airspeed_path="kalman", profile=PROFILE, seed=0
    )
    return trace, m


@pytest.mark.parametrize("airframe", HAND)
def test_nominal_throw_detected_within_1s_and_never_landed_in_air(airframe: str) -> None:
    trace, m = _metrics(airframe, [make_params(PROFILE)])
    assert not trace.failed_launch
    assert m.has_launch
    assert m.takeoff_delay_s[0] <= 1.0, m.takeoff_delay_s
    assert not m.missed_takeoff[0]
    assert m.false_landed_count[0] == 0 and m.false_landed_total_s[0] == 0.0
    assert not m.false_disarm[0] and not m.premature_takeoff[0] and not m.disarm_in_hand[0]


@pytest.mark.parametrize("airframe", HAND)
def test_handling_in_hand_with_minimum_veli_max_is_a_premature_takeoff(airframe: str) -> None:
    lowest = param_specs(PROFILE)["LNDFW_XYACC_MAX"].min
    base = make_params(PROFILE)
    points = [base, base.with_values({"LNDFW_VELI_MAX": lowest})]
    _trace, m = _metrics(
        airframe,
        points,
        handling_mode="carrying",
        handling_intensity=1.0,
        hold_duration_s=6.0,
        launch_detection_on=False,
    )
    assert m.premature_takeoff.tolist() == [False, True]


@pytest.mark.parametrize("airframe", HAND)
def test_weak_throw_is_reported_as_failed_launch(airframe: str) -> None:
    trace, m = _metrics(airframe, [make_params(PROFILE)], release_speed_factor=0.4)
    assert trace.failed_launch and m.failed_launch
    assert not m.has_launch  # excluded from takeoff statistics, not a detector error
