"""Fly one scenario draw in JSBSim and return its :class:`~fwland.core.trace.Trace`
(docs/scenarios.md, docs/airframes.md).

:func:`simulate` is the entry point: a fresh JSBSim session (:mod:`fwland.sim.session`, the only
jsbsim importer) for the draw's airframe, the plan of its scenario family
(:mod:`fwland.sim.plans`), the wind (:mod:`fwland.sim.world`) written after ``run_ic()``,
turbulence seeded through ``simulation/randomseed`` from :func:`fwland.core.seeding.int_seed`,
the stepping loop (:mod:`fwland.sim.loop`) and the recorded trace (:mod:`fwland.sim.record`).

Rates: JSBSim integrates by phase (:class:`PhysicsRates`, an integer number of sub-steps per
sample): near or on the ground and in the hand at the airframe's ``physics_dt_s`` or
:data:`MIN_PHYSICS_HZ`, whichever is finer; parked at :data:`REST_PHYSICS_HZ`; in free flight at
:data:`AIR_PHYSICS_HZ` (docs/world.md "Integration"). The Python pilot
(:mod:`fwland.sim.pilot`) runs at about :data:`CONTROL_HZ` and the recorder once per output
sample at ``rate_hz`` (default 200 Hz), so the Python work per JSBSim step stays small (see
``scripts/bench_sim.py``).

Errors: :class:`~fwland.sim.errors.SimulationDiverged` (NaN or blow-up) and
:class:`~fwland.sim.errors.SimulationTimeout` (wall clock over ``timeout_s``) are
:class:`~fwland.sim.errors.SimulationError` s; sweeps record them as failed runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from fwland.core import seeding
from fwland.core.trace import Trace, Vibration
from fwland.sim.airframes import get_airframe
from fwland.sim.draws import ScenarioDraw
from fwland.sim.loop import WindInputs, fly
from fwland.sim.plans import PlanContext, plan_flight
from fwland.sim.record import build_trace
from fwland.sim.scenarios import vibration_for
from fwland.sim.session import (
    EARTH_RATE_RAD_S,
    FT_M,
    R_PRIME_M,
    SLUG_KG,
    Session,
    initialise,
    milspec_w20_fps,
    set_environment,
)
from fwland.sim.world import SurfaceTurbulence, gust_series_m_s, wind_to_unit

#: JSBSim integration rate floor while a contact can touch or carries load: the lowest rate of
#: the convergence study (issue 14, ``scripts/study_convergence.py``, docs/world.md
#: "Integration") at which every flight fact and every detector metric stays within its
#: tolerance of a 1200 Hz reference. 400 Hz keeps the detector metrics but not the touchdown
#: sink of every landing; 200 Hz neither (and the contacts chatter while parked).
#: ``tests/integration/test_convergence.py`` keeps the tolerances.
MIN_PHYSICS_HZ = 600.0
#: In free flight (no contact within :data:`fwland.sim.loop.FREE_FLIGHT_AGL_M`, nothing held)
#: only the aerodynamics act, and the study accepts 200 Hz there.
AIR_PHYSICS_HZ = 200.0
#: Parked (stopped on the ground for a sample, the truth's rest criterion): the study keeps
#: the parked chatter and the rocking at 400 Hz.
REST_PHYSICS_HZ = 400.0


@dataclass(frozen=True)
class PhysicsRates:
    """JSBSim's rates by phase (Hz; each a whole number of steps per trace sample).

    ``contact_hz`` near or on the ground and in the hand, ``air_hz`` in free flight,
    ``rest_hz`` while parked. A model without the step-following servo rate
    (``fwland/physics/dt-ratio``, older user models) flies at ``contact_hz`` throughout.
    """

    contact_hz: float = MIN_PHYSICS_HZ
    air_hz: float = AIR_PHYSICS_HZ
    rest_hz: float = REST_PHYSICS_HZ

    @classmethod
    def fixed(cls, hz: float) -> PhysicsRates:
        """One rate in every phase."""
        return cls(hz, hz, hz)

    @property
    def is_fixed(self) -> bool:
        return self.contact_hz == self.air_hz == self.rest_hz

    def label(self) -> str:
        """``600`` or ``600/200/400`` (contact / air / rest)."""
        if self.is_fixed:
            return f"{self.contact_hz:g}"
        return f"{self.contact_hz:g}/{self.air_hz:g}/{self.rest_hz:g}"


DEFAULT_PHYSICS = PhysicsRates()


#: The pilot runs at about this rate, on every round(rate_hz / CONTROL_HZ)-th sample (every 2nd
#: at the default 200 Hz): PX4's fixed-wing controllers run at 50-250 Hz, and it halves the
#: Python cost per JSBSim step.
CONTROL_HZ = 100.0


def simulate(
    draw: ScenarioDraw,
    *,
    rate_hz: float = 200.0,
    timeout_s: float | None = None,
    model_properties: Mapping[str, float] | None = None,
    vibration: Vibration | None = None,
    physics_hz: float | PhysicsRates | None = None,
    control_hz: float | None = None,
) -> Trace:
    """Fly ``draw`` in a fresh JSBSim instance and return its trace sampled at ``rate_hz``.

    ``model_properties``: JSBSim properties of the model written before the flight (studies,
    e.g. ``{"fwland/aero/ground-effect": 0.0}`` to fly without ground effect).
    ``physics_hz`` / ``control_hz``: the JSBSim and pilot rates instead of the defaults (the
    convergence study): a number is one rate in every phase, a :class:`PhysicsRates` one per
    phase; JSBSim takes ``ceil(hz / rate_hz)`` steps per sample.

    Deterministic: the same draw gives a bit-identical trace in any process. Raises
    :class:`~fwland.sim.errors.SimulationDiverged` on NaN/blow-up and
    :class:`~fwland.sim.errors.SimulationTimeout` when the wall clock exceeds ``timeout_s``
    (None: no limit). ``vibration``: the IMU vibration at the reference roughness instead of the
    airframe's (a calibration file's, docs/calibration.md); the surface still scales its ground
    share.
    """
    if not rate_hz >= 50.0:
        raise ValueError(f"rate_hz must be >= 50 Hz, got {rate_hz}")
    key = draw.key
    af = get_airframe(key.airframe)
    if physics_hz is None:
        # the model's step is its contacts' (fwland.sim.airframes): a floor on the ground only
        model_hz = 1.0 / af.physics_dt_s
        contact_hz = max(model_hz, DEFAULT_PHYSICS.contact_hz)
        rest_hz = min(max(model_hz, DEFAULT_PHYSICS.rest_hz), contact_hz)
        rates = PhysicsRates(contact_hz, DEFAULT_PHYSICS.air_hz, rest_hz)
    elif isinstance(physics_hz, PhysicsRates):
        rates = physics_hz
    else:
        rates = PhysicsRates.fixed(physics_hz)

    def steps(hz: float) -> int:
        return max(1, math.ceil(hz / rate_hz - 1e-9))

    subs = (steps(rates.contact_hz), steps(rates.air_hz), steps(rates.rest_hz))
    sub = subs[0]
    dt = 1.0 / rate_hz
    jsbsim_seed = seeding.int_seed(key.seed, key.airframe, key.scenario, key.draw_index, "jsbsim")
    sess = Session(af, dt / sub, jsbsim_seed)
    wind = draw.values.wind
    surface = draw.values.surface
    div = max(1, round(rate_hz / (CONTROL_HZ if control_hz is None else control_hz)))
    vibration = vibration_for(af, surface, vibration)
    plan = plan_flight(sess, draw, PlanContext(dt * div, rate_hz, vibration))
    n_max = math.ceil(plan.t_max_s * rate_hz) + 1
    plan.pilot.va_min_m_s = 1.1 * af.stall_speed_m_s
    for name, value in (model_properties or {}).items():
        sess.set(name, value)
    initialise(sess, plan.init)
    set_environment(sess, wind, surface)
    for _ in range(round(plan.preroll_s * rate_hz * sub)):
        sess.fdm.run()
    to_n, to_e = wind_to_unit(wind)
    turb = None
    if wind.turbulence_on and wind.wind_u10_m_s > 0.0:
        turb = SurfaceTurbulence(wind, surface.z0_m, key, n_max, dt)
    gust = gust_series_m_s(wind, key, n_max, rate_hz)
    w20 = milspec_w20_fps(wind, surface)
    inputs = WindInputs(gust, wind.wind_u10_m_s, surface.z0_m, to_n, to_e, turb, w20)
    if not sess.multirate:
        subs = (sub, sub, sub)
    rec = fly(sess, plan, inputs, (subs, div), rate_hz, timeout_s)
    # JSBSim's gravitation minus the centrifugal term of Earth's rotation at the equator, so that
    # a vehicle at rest has zero kinematic acceleration (JSBSim integrates in the ECI frame).
    g_m_s2 = sess.get("accelerations/gravity-ft_sec2") * FT_M - EARTH_RATE_RAD_S**2 * R_PRIME_M
    mass_kg = sess.get("inertia/mass-slugs") * SLUG_KG
    physics = (rate_hz * subs[0], rate_hz * subs[1], rate_hz * subs[2])
    rates_hz = (rate_hz, physics, rate_hz / div)
    return build_trace(draw, plan, rec, rates_hz, g_m_s2, mass_kg, vibration, gust=inputs.gust_m_s)
