"""Airframe registry: the facts the simulator and autopilot need about each JSBSim model.

Pure data (no jsbsim import: only :mod:`fwland.sim` talks to JSBSim). Each :class:`Airframe`
names its JSBSim model (``aircraft/<model_name>/<model_name>.xml``) and states the numbers from
SPEC 12 plus the values measured on the models (see ``tests/integration/test_aircraft*.py``).

JSBSim interface shared by all three models (property names C writes/reads):

- ``fcs/throttle-cmd-norm`` 0..1 (brushless motor, no zero-rpm spike).
- ``fcs/elevator-cmd-norm`` -1..1, +1 = trailing edge down (nose down; Beard & McLain sign).
- ``fcs/aileron-cmd-norm`` -1..1, +1 = roll right (positive roll moment).
- ``fcs/rudder-cmd-norm`` -1..1 (aerosonde only; +1 = positive delta_r, nose left, C_n_dr < 0).
  Flying wings mix elevator/aileron commands into elevons inside the model
  (d_left = de + da, d_right = de - da, clipped to +-30 deg, rate limited).
- ``fcs/left-brake-cmd-norm``, ``fcs/right-brake-cmd-norm`` 0..1 (aerosonde main wheels).
- ``external_reactions/hold/magnitude`` (lbf) with direction ``external_reactions/hold/x|y|z``
  in the LOCAL (NED) frame, applied at the CG; default direction (0, 0, -1) = up.
- ``external_reactions/throw/magnitude`` (lbf), direction ``external_reactions/throw/x|y|z`` in
  the BODY frame at the CG; default direction (1, 0, 0) = along the nose.
- Contacts: ``gear/unit[i]/WOW`` and the per-contact force for ``i`` in the order of
  :attr:`Airframe.contact_names`; ``gear/wow`` ignores STRUCTURE contacts (SPEC 12.5).
- Friction per run: ``ground/static-friction-factor`` scales the static AND the sliding
  coefficient of every contact (see each model's header and :attr:`Airframe.sliding_mu_model`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from fwland.errors import FwlandError

#: Environment variable that overrides :func:`aircraft_dir`.
AIRCRAFT_DIR_ENV = "FWLAND_AIRCRAFT_DIR"

#: Newtons per pound-force (JSBSim external forces are in lbf).
N_PER_LBF = 4.4482216152605

HAND_SCENARIOS: tuple[str, ...] = ("approach", "hand_launch", "loiter", "ground_wind")
RUNWAY_SCENARIOS: tuple[str, ...] = ("approach", "loiter", "ground_wind")


@dataclass(frozen=True)
class Airframe:
    """Facts about one airframe (SI). ``contact_names`` are in JSBSim ``gear/unit[i]`` order.

    ``stall_speed_m_s`` is SPEC 12's stated stall speed at ``mass_kg`` (sea level);
    ``approach_speed_m_s`` and ``glide_slope_deg`` are the nominal approach;
    ``max_touchdown_pitch_deg`` is the pitch above which the tail contact strikes first;
    ``sliding_mu_model`` is the sliding coefficient written in the XML (the per-run factor is
    ``mu_drawn / sliding_mu_model``); ``physics_dt_s`` is the recommended JSBSim step.
    """

    name: str
    title: str
    model_name: str
    mass_kg: float
    span_m: float
    wing_area_m2: float
    chord_m: float
    stall_speed_m_s: float
    cruise_speed_m_s: float
    launch: str  # "hand" | "runway"
    landing: str  # "belly" | "wheels"
    scenarios: tuple[str, ...]
    controls: str  # "elevons" | "conventional"
    approach_speed_m_s: float
    glide_slope_deg: float
    flare_height_m: float
    max_touchdown_pitch_deg: float
    min_touchdown_pitch_deg: float
    hand_launch_speed_m_s: float  # nominal release airspeed (nan for runway airframes)
    static_thrust_n: float  # measured at full throttle, zero airspeed, sea level
    max_throttle: float
    max_deflection_deg: float  # elevon (or elevator/aileron/rudder) travel
    contact_names: tuple[str, ...]
    wheel_names: tuple[str, ...]  # BOGEY contacts (subset of contact_names)
    sliding_mu_model: float
    static_mu_model: float
    physics_dt_s: float

    @property
    def weight_n(self) -> float:
        """Weight at standard gravity (N)."""
        return self.mass_kg * 9.80665

    @property
    def weight_lbf(self) -> float:
        """Weight in lbf, the unit of JSBSim's ``external_reactions/*/magnitude``."""
        return self.weight_n / N_PER_LBF

    @property
    def wheel_indices(self) -> tuple[int, ...]:
        """``gear/unit[i]`` indices of the wheels."""
        return tuple(self.contact_names.index(w) for w in self.wheel_names)


_FLYING_WING_CONTACTS = (
    "nose",
    "left_belly",
    "right_belly",
    "tail",
    "left_wingtip",
    "right_wingtip",
)
_AEROSONDE_CONTACTS = (
    "nose_wheel",
    "left_main_wheel",
    "right_main_wheel",
    "tail",
    "left_wingtip",
    "right_wingtip",
    "belly",
)

AIRFRAMES: dict[str, Airframe] = {
    "skywalker_x8": Airframe(
        name="skywalker_x8",
        title="Skywalker X8 2.1 m flying wing (Gryte et al. 2018)",
        model_name="skywalker_x8",
        mass_kg=3.364,
        span_m=2.1,
        wing_area_m2=0.75,
        chord_m=0.3571,
        stall_speed_m_s=8.5,  # SPEC 12.1: model stall about 8-9 m/s
        cruise_speed_m_s=18.0,
        launch="hand",
        landing="belly",
        scenarios=HAND_SCENARIOS,
        controls="elevons",
        approach_speed_m_s=12.0,
        glide_slope_deg=5.0,
        flare_height_m=1.5,
        max_touchdown_pitch_deg=12.0,
        min_touchdown_pitch_deg=-4.0,
        hand_launch_speed_m_s=12.0,
        static_thrust_n=22.0,
        max_throttle=1.0,
        max_deflection_deg=30.0,
        contact_names=_FLYING_WING_CONTACTS,
        wheel_names=(),
        sliding_mu_model=0.35,
        static_mu_model=0.5,
        physics_dt_s=1.0 / 400.0,
    ),
    "zagi": Airframe(
        name="zagi",
        title="Zagi 1.42 m flying wing (Beard & McLain 2012, App. E)",
        model_name="zagi",
        mass_kg=1.56,
        span_m=1.4224,
        wing_area_m2=0.2589,
        chord_m=0.3302,
        stall_speed_m_s=10.5,  # SPEC 12.2: about 10-11 m/s
        cruise_speed_m_s=15.0,
        launch="hand",
        landing="belly",
        scenarios=HAND_SCENARIOS,
        controls="elevons",
        approach_speed_m_s=13.0,
        glide_slope_deg=5.0,
        flare_height_m=1.2,
        max_touchdown_pitch_deg=12.0,
        min_touchdown_pitch_deg=-4.0,
        hand_launch_speed_m_s=13.0,
        static_thrust_n=8.0,
        max_throttle=1.0,
        max_deflection_deg=30.0,
        contact_names=_FLYING_WING_CONTACTS,
        wheel_names=(),
        sliding_mu_model=0.35,
        static_mu_model=0.5,
        physics_dt_s=1.0 / 400.0,
    ),
    "aerosonde": Airframe(
        name="aerosonde",
        title="Aerosonde 2.9 m UAV, added tricycle gear (Beard & McLain, 2nd-ed. set)",
        model_name="aerosonde",
        mass_kg=11.0,
        span_m=2.8956,
        wing_area_m2=0.55,
        chord_m=0.18994,
        stall_speed_m_s=16.5,  # SPEC 12.3: about 15-18 m/s
        cruise_speed_m_s=25.0,
        launch="runway",
        landing="wheels",
        scenarios=RUNWAY_SCENARIOS,
        controls="conventional",
        approach_speed_m_s=21.0,
        glide_slope_deg=4.0,
        flare_height_m=2.0,
        max_touchdown_pitch_deg=10.0,
        min_touchdown_pitch_deg=-1.0,
        hand_launch_speed_m_s=float("nan"),
        static_thrust_n=85.0,
        max_throttle=1.0,
        max_deflection_deg=30.0,
        contact_names=_AEROSONDE_CONTACTS,
        wheel_names=("nose_wheel", "left_main_wheel", "right_main_wheel"),
        sliding_mu_model=0.5,
        static_mu_model=0.8,
        physics_dt_s=1.0 / 400.0,
    ),
}


def get_airframe(name: str) -> Airframe:
    """Return the airframe called ``name``; :class:`FwlandError` lists the valid names."""
    try:
        return AIRFRAMES[name]
    except KeyError:
        valid = ", ".join(sorted(AIRFRAMES))
        raise FwlandError(
            f"unknown airframe {name!r}; valid airframes: {valid} (see `fwland airframes`)"
        ) from None


def aircraft_dir() -> Path:
    """Absolute directory holding ``<model>/<model>.xml`` for every airframe.

    Order: ``$FWLAND_AIRCRAFT_DIR`` if set; else the checkout's ``aircraft/`` (next to the
    ``fwland`` package); else ``fwland/aircraft/`` installed in the wheel. Raises
    :class:`FwlandError` when the chosen directory does not exist.
    """
    env = os.environ.get(AIRCRAFT_DIR_ENV)
    if env:
        path = Path(env).expanduser().resolve()
        if not path.is_dir():
            raise FwlandError(f"{AIRCRAFT_DIR_ENV}={env!r} is not a directory; unset it or fix it")
        return path
    pkg = Path(__file__).resolve().parent
    for candidate in (pkg.parent / "aircraft", pkg / "aircraft"):
        if candidate.is_dir():
            return candidate
    raise FwlandError(
        f"no aircraft models found in {pkg.parent / 'aircraft'} or {pkg / 'aircraft'}; "
        f"reinstall fwland or set {AIRCRAFT_DIR_ENV}"
    )


def model_path(name: str) -> Path:
    """Path of the JSBSim model file ``<aircraft_dir>/<model>/<model>.xml`` of airframe ``name``."""
    af = get_airframe(name)
    return aircraft_dir() / af.model_name / f"{af.model_name}.xml"
