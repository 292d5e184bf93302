"""The JSBSim session of one flight: the only module that imports :mod:`jsbsim` (docs/world.md).

One fresh ``FGFDMExec`` per run (a reused one is not bit-identical), console silenced, the model
loaded from :func:`fwland.sim.airframes.model_root`, property node handles cached for the loop
(:mod:`fwland.sim.loop`). Units: JSBSim's imperial units stop here; the conversion constants are
below. :func:`initialise` writes the initial conditions, :func:`set_environment` the wind profile
inputs (after ``run_ic()``), turbulence and surface friction, :class:`Commands` the pilot's
outputs and the per-sample gusts.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsbsim

from fwland.sim.airframes import N_PER_LBF, Airframe, model_root
from fwland.sim.draws import Surface, Wind
from fwland.sim.errors import SimulationError
from fwland.sim.pilot import Pilot
from fwland.sim.world import (
    REFERENCE_HEIGHT_M,
    TURBULENCE_FADE_TOP_M,
    log_law_factor,
    wind_to_unit,
)

FT_M = 0.3048
LBF_N = N_PER_LBF
SLUG_KG = 14.59390294
SLUG_FT3_KG_M3 = 515.3788184
LBFFT_NM = LBF_N * FT_M
SLUGFT2_KGM2 = SLUG_KG * FT_M * FT_M
#: WGS84 radii of curvature at the equator (the runs start at lat = lon = 0).
R_MERIDIAN_M = 6335439.327
R_PRIME_M = 6378137.0
#: WGS84 Earth rotation rate.
EARTH_RATE_RAD_S = 7.292115e-5

JSBSIM_VERSION: str = str(jsbsim.__version__)


# Row layout of one recorded sample (JSBSim units; converted after the run).
STATE_PROPS: tuple[str, ...] = (
    "position/lat-geod-rad",  # 0
    "position/long-gc-rad",  # 1
    "position/h-agl-ft",  # 2
    "velocities/vtrue-fps",  # 3
    "aero/alpha-rad",  # 4
    "aero/beta-rad",  # 5
    "atmosphere/rho-slugs_ft3",  # 6
    "velocities/v-north-fps",  # 7
    "velocities/v-east-fps",  # 8
    "velocities/v-down-fps",  # 9
    "atmosphere/total-wind-north-fps",  # 10
    "atmosphere/total-wind-east-fps",  # 11
    "atmosphere/total-wind-down-fps",  # 12
    "forces/fbx-total-lbs",  # 13
    "forces/fby-total-lbs",  # 14
    "forces/fbz-total-lbs",  # 15
    "velocities/p-rad_sec",  # 16
    "velocities/q-rad_sec",  # 17
    "velocities/r-rad_sec",  # 18
    "attitude/phi-rad",  # 19
    "attitude/theta-rad",  # 20
    "attitude/psi-rad",  # 21
    "fcs/throttle-cmd-norm",  # 22
)
N_STATE = len(STATE_PROPS)
#: The model property by which the step changes the servo rate limits (aircraft/*/*.xml).
DT_RATIO_PROP = "fwland/physics/dt-ratio"


class Session:
    """One fresh JSBSim instance of one airframe, with cached property node handles."""

    def __init__(self, af: Airframe, dt_s: float, randomseed: int) -> None:
        jsbsim.FGJSBBase().debug_lvl = 0
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.disable_output()
        fdm.set_aircraft_path(str(model_root(af.name)))
        # before the model loads: JSBSim fixes each flight-control component's step (a servo's
        # rate limit per step) when it is built, at the step set then (1/120 s by default)
        fdm.set_dt(dt_s)
        if not fdm.load_model(af.model_name):
            raise SimulationError(f"JSBSim could not load model {af.model_name!r}")
        fdm["simulation/randomseed"] = float(randomseed)
        fdm["ic/h-agl-ft"] = 100.0
        fdm.run_ic()  # computes the mass properties (inertia/*) the planners read
        self.fdm = fdm
        self.af = af
        self.dt_load_s = dt_s
        self.pm = fdm.get_property_manager()
        # models whose servo rates follow the step (docs/world.md): older user models lack it
        # and fly at the load step throughout
        self._dt_ratio = self.setter(DT_RATIO_PROP) if self.pm.hasNode(DT_RATIO_PROP) else None
        self.contact_prefix = [self._contact_prefix(i) for i in range(len(af.contact_names))]

    @property
    def multirate(self) -> bool:
        """Whether the physics step may change during the run (:meth:`set_step`)."""
        return self._dt_ratio is not None

    def set_step(self, dt_s: float) -> None:
        """Integrate the next steps at ``dt_s`` (a :attr:`multirate` model only): JSBSim's
        step and the model's ``fwland/physics/dt-ratio``, which scales the servo rate limits
        built for the load step."""
        assert self._dt_ratio is not None
        self.fdm.set_dt(dt_s)
        self._dt_ratio(dt_s / self.dt_load_s)

    def _contact_prefix(self, i: int) -> str:
        for base in ("contact/unit", "gear/unit"):
            if self.pm.hasNode(f"{base}[{i}]/WOW"):
                return f"{base}[{i}]"
        raise SimulationError(
            f"model {self.af.model_name!r} has no contact {i} ({self.af.contact_names[i]})"
        )

    def node(self, name: str) -> Any:
        """The property node ``name`` (raises if the model does not define it)."""
        node = self.pm.get_node(name, False)
        if node is None:
            raise SimulationError(f"model {self.af.model_name!r} has no property {name!r}")
        return node

    def getter(self, name: str) -> Callable[[], float]:
        """A bound reader of property ``name`` (nan when the model lacks it)."""
        node = self.pm.get_node(name, False)
        if node is None:
            return lambda: math.nan
        return node.get_double_value

    def setter(self, name: str) -> Callable[[float], Any]:
        """A bound writer of property ``name`` (created if missing, e.g. a wind input)."""
        node = self.pm.get_node(name, True)
        assert node is not None
        return node.set_double_value

    def set(self, name: str, value: float) -> None:
        """Write one property by name (setup only; loops use :meth:`setter`)."""
        self.fdm[name] = float(value)

    def get(self, name: str) -> float:
        """Read one property by name (setup only)."""
        return float(self.fdm[name])

    def contact_offsets_m(self) -> list[tuple[float, float, float]]:
        """Contact positions relative to the CG in body FRD axes (m)."""
        cg = [self.get(f"inertia/cg-{a}-in") for a in "xyz"]
        out = []
        for pre in self.contact_prefix:
            x, y, z = (self.get(f"{pre}/{a}-position") for a in "xyz")
            # structural frame: x aft, y right, z up (inches) -> body FRD (m)
            out.append((-(x - cg[0]) * 0.0254, (y - cg[1]) * 0.0254, -(z - cg[2]) * 0.0254))
        return out


@dataclass(frozen=True)
class InitialState:
    """Initial conditions (SI, NED; position relative to the origin at lat = lon = 0)."""

    north_m: float
    east_m: float
    height_m: float
    v_ned_m_s: tuple[float, float, float]
    roll_rad: float
    pitch_rad: float
    yaw_rad: float


def initialise(sess: Session, init: InitialState) -> None:
    s = sess.set
    s("ic/terrain-elevation-ft", 0.0)
    s("ic/lat-geod-rad", init.north_m / R_MERIDIAN_M)
    s("ic/long-gc-rad", init.east_m / R_PRIME_M)
    s("ic/h-agl-ft", init.height_m / FT_M)
    s("ic/phi-rad", init.roll_rad)
    s("ic/theta-rad", init.pitch_rad)
    s("ic/psi-true-rad", init.yaw_rad)
    for name, v in zip(("vn", "ve", "vd"), init.v_ned_m_s, strict=True):
        s(f"ic/{name}-fps", v / FT_M)
    for r in "pqr":
        s(f"ic/{r}-rad_sec", 0.0)
    if not sess.fdm.run_ic():
        raise SimulationError(f"JSBSim run_ic() failed for {sess.af.name}")


def set_environment(sess: Session, wind: Wind, surface: Surface) -> None:
    """Wind profile inputs of the ``fwland world`` system (after run_ic, docs/world.md),
    JSBSim's turbulence and the surface friction (drawn static and sliding mu per contact)."""
    to_n, to_e = wind_to_unit(wind)
    sess.set("fwland/wind/u10-fps", wind.wind_u10_m_s / FT_M)
    sess.set("fwland/wind/z0-ft", surface.z0_m / FT_M)
    sess.set("fwland/wind/inv-ln-ref", 1.0 / math.log(REFERENCE_HEIGHT_M / surface.z0_m))
    # the first step's wind (run_ic overwrote it) and its direction, which FGWinds keeps while
    # the system scales the magnitude with the height
    h = sess.get("position/h-agl-ft") * FT_M
    u = max(wind.wind_u10_m_s * log_law_factor(h, surface.z0_m), 1e-9)
    sess.set("atmosphere/wind-north-fps", u * to_n / FT_M)
    sess.set("atmosphere/wind-east-fps", u * to_e / FT_M)
    sess.set("atmosphere/wind-down-fps", 0.0)
    if wind.turbulence_on and wind.wind_u10_m_s > 0.0:
        sess.set("atmosphere/turb-type", 3.0)  # Milspec (Dryden); below 1000 ft: on/off
        sess.set("atmosphere/turbulence/milspec/severity", 3.0)
        sess.set("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps", 0.0)  # the loop's
    else:
        sess.set("atmosphere/turb-type", 0.0)
    # the drawn friction on every contact: static while it sticks (and a wheel's braking
    # coefficient, rolling + brake * (static - rolling)), sliding while it slides
    af = sess.af
    for pre in sess.contact_prefix:
        sess.set(f"{pre}/static_friction_coeff", surface.mu_static)
        sess.set(f"{pre}/dynamic_friction_coeff", surface.mu_sliding)
    if af.wheel_names and math.isfinite(surface.mu_rolling):
        for i in af.wheel_indices:
            sess.set(f"{sess.contact_prefix[i]}/rolling_friction_coeff", surface.mu_rolling)


def milspec_w20_fps(wind: Wind, surface: Surface) -> float:
    """JSBSim's Milspec 20 ft wind for this run (ft/s): the log-law wind at 20 ft, 0 when
    turbulence is off. The loop writes it times the height weight every sample."""
    if not (wind.turbulence_on and wind.wind_u10_m_s > 0.0):
        return 0.0
    return wind.wind_u10_m_s * log_law_factor(TURBULENCE_FADE_TOP_M, surface.z0_m) / FT_M


class Commands:
    """Bound writers of the pilot's commands (only the properties the model has)."""

    def __init__(self, sess: Session) -> None:
        pm = sess.pm
        names = [
            "fcs/throttle-cmd-norm",
            "fcs/elevator-cmd-norm",
            "fcs/aileron-cmd-norm",
            "fcs/rudder-cmd-norm",
            "fcs/left-brake-cmd-norm",
            "fcs/right-brake-cmd-norm",
            "fcs/steer-cmd-norm",
        ]
        self.has = [pm.hasNode(n) for n in names]
        self.set = [sess.setter(n) for n in names]
        self.hold = [
            sess.setter(f"external_reactions/hold/{c}") for c in ("magnitude", "x", "y", "z")
        ]
        self.moment = [
            sess.setter(f"external_reactions/hold-moment/{c}")
            for c in ("magnitude-lbsft", "l", "m", "n")
        ]
        self.throw = sess.setter("external_reactions/throw/magnitude")
        self.gust_n = sess.setter("atmosphere/gust-north-fps")
        self.gust_e = sess.setter("atmosphere/gust-east-fps")
        self.gust_d = sess.setter("atmosphere/gust-down-fps")
        self.w20 = sess.setter("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps")

    def write(self, p: Pilot) -> None:
        s = self.set
        s[0](p.throttle)
        s[1](p.elevator)
        s[2](p.aileron)
        if self.has[3]:
            s[3](p.rudder)
        if self.has[4]:
            s[4](p.brake)
            s[5](p.brake)
        if self.has[6]:
            s[6](p.steer)

    def write_hand(self, p: Pilot) -> None:
        _vec(self.hold, p.hold_n, 1.0 / LBF_N)
        _vec(self.moment, p.hold_moment_nm, 1.0 / LBFFT_NM)
        self.throw(p.throw_n / LBF_N)


def _vec(setters: list[Callable[[float], Any]], v: tuple[float, float, float], k: float) -> None:
    mag = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    setters[0](mag * k)
    if mag > 0.0:
        setters[1](v[0] / mag)
        setters[2](v[1] / mag)
        setters[3](v[2] / mag)


def jsbsim_engine_dir() -> Path | None:
    """JSBSim's own engine directory (stock engines a model may name), if it has one."""
    root = Path(jsbsim.get_default_root_dir()) / "engine"
    return root if root.is_dir() else None


@contextlib.contextmanager
def _console_to(path: Path) -> Iterator[None]:
    """JSBSim's C++ console output (file descriptors 1 and 2) into ``path`` meanwhile."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(path, "wb") as sink:
            os.dup2(sink.fileno(), 1)
            os.dup2(sink.fileno(), 2)
            yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved:
            os.close(fd)


def load_problem(af: Airframe) -> str | None:
    """None if JSBSim loads ``af``'s model from :func:`model_root`, else why not (one line:
    JSBSim's own first message, its console output kept off the terminal)."""
    with tempfile.TemporaryDirectory(prefix="fwland-jsbsim-") as tmp:
        log = Path(tmp) / "console.txt"
        with _console_to(log):
            jsbsim.FGJSBBase().debug_lvl = 0
            fdm = jsbsim.FGFDMExec(None)
            fdm.set_debug_level(0)
            fdm.disable_output()
            fdm.set_aircraft_path(str(model_root(af.name)))
            try:
                ok = bool(fdm.load_model(af.model_name))
            except Exception as exc:  # JSBSim raises for some malformed content
                ok, text = False, f"{type(exc).__name__}: {exc}"
            else:
                text = ""
        said = " ".join(log.read_text(errors="replace").split())
    if ok:
        return None
    detail = text or said or "no message"
    return f"JSBSim cannot load it: {detail[:300]}"
