"""The physics rates are converged (issue 14; docs/world.md "Integration"): four draws without
JSBSim's per-step turbulence (approaches, a hand launch, a parked vehicle in wind) flown at the
default per-phase rates (600 Hz near the ground and in the hand, 200 Hz in free flight, 400 Hz
parked), at 600 Hz throughout and at the 1200 Hz reference stay within the study's tolerances
(:data:`fwland.study.convergence.DEFAULT_TOLERANCES`: flight facts, detector delays and events
at the PX4 default), and the rates below fail them where the study found it: 400 Hz throughout
on the aerosonde's touchdown sink (draw 0 of its approaches), 200 Hz throughout on the parked
contact chatter. The whole study is ``scripts/study_convergence.py``."""

from __future__ import annotations

import tempfile
from typing import Any

import pytest

from fwland.sim.simulator import DEFAULT_PHYSICS, MIN_PHYSICS_HZ, PhysicsRates
from fwland.study.convergence import (
    REFERENCE_PHYSICS_HZ,
    STUDY_TRACE_HZ,
    compare,
    fly_at,
    passes,
)
from fwland.study.plan import SimTask, SweepConfig, plan_sweep

pytestmark = pytest.mark.jsbsim

#: (airframe, scenario, draw): draws of the default study (seed 0) without JSBSim turbulence.
DRAWS = (
    ("skywalker_x8", "approach", 0),
    ("zagi", "hand_launch", 1),
    ("zagi", "ground_wind", 1),
    ("aerosonde", "approach", 0),
)


def _task(airframe: str, scenario: str, draw: int) -> SimTask:
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_sweep(
            SweepConfig(airframes=(airframe,), scenarios=(scenario,), runs=draw + 1, output_dir=tmp)
        )
    return next(t for t in plan.tasks() if t.run.draw_index == draw)


@pytest.fixture(scope="module")
def flights() -> dict[float | PhysicsRates, list[dict[str, Any]]]:
    tasks = [_task(*d) for d in DRAWS]
    rates: tuple[float | PhysicsRates, ...] = (
        REFERENCE_PHYSICS_HZ,
        MIN_PHYSICS_HZ,
        DEFAULT_PHYSICS,
    )
    out = {r: [fly_at(t, r, STUDY_TRACE_HZ) for t in tasks] for r in rates}
    out[400.0] = [fly_at(tasks[3], 400.0, STUDY_TRACE_HZ)]  # the aerosonde's landing
    out[200.0] = [fly_at(tasks[2], 200.0, STUDY_TRACE_HZ)]  # the parked one
    return out


def _default_points(runs: list[dict[str, Any]], index: int) -> dict[str, list[dict[str, int]]]:
    return {"default": [dict.fromkeys(r["metrics"], index) for r in runs]}


def test_the_default_rates_are_the_studys_and_below_the_reference() -> None:
    assert PhysicsRates(600.0, 200.0, 400.0) == DEFAULT_PHYSICS
    assert DEFAULT_PHYSICS.contact_hz == MIN_PHYSICS_HZ < REFERENCE_PHYSICS_HZ
    for hz in (DEFAULT_PHYSICS.contact_hz, DEFAULT_PHYSICS.air_hz, DEFAULT_PHYSICS.rest_hz):
        assert hz % STUDY_TRACE_HZ == 0  # whole JSBSim steps per trace sample


@pytest.mark.parametrize("rates", [MIN_PHYSICS_HZ, DEFAULT_PHYSICS], ids=["600", "per-phase"])
def test_default_rate_within_tolerances_of_the_reference(
    flights: dict[float | PhysicsRates, list[dict[str, Any]]], rates: float | PhysicsRates
) -> None:
    ref, runs = flights[REFERENCE_PHYSICS_HZ], flights[rates]
    assert all(r["status"] == "ok" for r in (*ref, *runs))
    assert all(r["facts"]["jsbsim_turbulence"] == 0.0 for r in ref)
    with tempfile.TemporaryDirectory() as tmp:
        index = plan_sweep(SweepConfig(runs=1, output_dir=tmp)).default_index  # the PX4 default
    figures = compare(ref, runs, _default_points(ref, index))
    assert passes(figures) == []
    # every fact the draws have was compared (not vacuously within)
    for name in (
        "t_touchdown_s",
        "slide_distance_m",
        "release_airspeed_m_s",
        "touchdown_sink_m_s",
        "parked_f_z_sd_m_s2",
    ):
        assert figures[f"{name}_within"] == 1.0, name
    assert figures["events_same_default"] == 1.0


def test_400_hz_fails_the_touchdown_sink_tolerance(
    flights: dict[float | PhysicsRates, list[dict[str, Any]]],
) -> None:
    ref = [flights[REFERENCE_PHYSICS_HZ][3]]
    figures = compare(ref, flights[400.0], _default_points(ref, 0))
    assert figures["touchdown_sink_m_s_within"] == 0.0  # 0.44 against 0.38 m/s
    assert figures["events_same_default"] == 1.0  # the detector does not see it
    assert any("touchdown_sink_m_s" in f for f in passes(figures))


def test_200_hz_fails_the_parked_contact_tolerance(
    flights: dict[float | PhysicsRates, list[dict[str, Any]]],
) -> None:
    ref = [flights[REFERENCE_PHYSICS_HZ][2]]
    figures = compare(ref, flights[200.0], _default_points(ref, 0))
    assert figures["parked_f_z_sd_m_s2_within"] == 0.0
    assert any("parked_f_z_sd_m_s2" in f for f in passes(figures))
