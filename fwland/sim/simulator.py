"""Fly one scenario draw in JSBSim and return its :class:`~fwland.core.trace.Trace` (SPEC 7, 12.5).

The only module that imports :mod:`jsbsim`. One fresh ``FGFDMExec`` per run (a reused one is not
bit-identical, SPEC 12.5), console silenced, the model loaded from
:func:`fwland.sim.airframes.aircraft_dir`, wind written after ``run_ic()``, turbulence seeded
through ``simulation/randomseed`` from :func:`fwland.core.seeding.int_seed`, property node handles
in the loop.

Rates: JSBSim integrates at the airframe's ``physics_dt_s`` or :data:`MIN_PHYSICS_HZ`,
whichever is finer (an integer number of sub-steps per sample); the Python pilot
(:mod:`fwland.sim.pilot`) and the recorder run once per output sample at ``rate_hz`` (default
200 Hz), so the Python work per JSBSim step stays small (see ``scripts/bench_sim.py``).

Truth (SPEC 7): ``on_ground`` = any contact (wheel or structure) has weight on it, read per
contact (``gear/wow`` ignores STRUCTURE); ``held`` = in the thrower's hand (before release);
``airborne`` = neither. ``t_touchdown_s`` = first on_ground sample after an airborne one;
``t_rest_s`` = the first instant at which the vehicle has been at rest (ground speed < 0.1 m/s,
|vz| < 0.05 m/s, every body rate < 0.01 rad/s) for 0.5 s, counted only off the hand.
``f_*`` is the ideal IMU at the CG: all non-gravitational forces (aero, thrust, ground, hand)
over mass; ``a_*`` is the kinematic NED acceleration ``R_nb f + g``.

Errors: :class:`SimulationDiverged` (NaN or blow-up) and :class:`SimulationTimeout` (wall clock
over ``timeout_s``) are :class:`SimulationError` s; sweeps record them as failed runs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import jsbsim
import numpy as np

from fwland.core import seeding
from fwland.core.trace import Trace
from fwland.sim import pilot as ap
from fwland.sim.airframes import Airframe, aircraft_dir, get_airframe
from fwland.sim.scenarios import ScenarioDraw, runup_speed_m_s

FT_M = 0.3048
LBF_N = 4.4482216152605
SLUG_KG = 14.59390294
SLUG_FT3_KG_M3 = 515.3788184
LBFFT_NM = LBF_N * FT_M
SLUGFT2_KGM2 = SLUG_KG * FT_M * FT_M
#: WGS84 radii of curvature at the equator (the runs start at lat = lon = 0).
R_MERIDIAN_M = 6335439.327
R_PRIME_M = 6378137.0
#: WGS84 Earth rotation rate.
EARTH_RATE_RAD_S = 7.292115e-5
#: SPEC 7 rest thresholds.
REST_GROUNDSPEED_M_S = 0.1
REST_VZ_M_S = 0.05
REST_RATE_RAD_S = 0.01
REST_HOLD_S = 0.5
#: PX4 defaults of FW_LAUN_AC_THLD (m/s^2) and FW_LAUN_AC_T (s), SPEC 4: the simulated
#: vehicle's own launch detector that starts the motor (see motor_start_s).
LAUNCH_ACCEL_THRESHOLD_M_S2 = 30.0
LAUNCH_ACCEL_TIME_S = 0.05
#: JSBSim integration rate floor. Measured on the X8 nominal approach (scripts/bench_sim.py):
#: touchdown sink 0.455 m/s at 400 Hz, 0.411 at 600 Hz, 0.411 at 800 Hz (converged), and
#: sim/bare-run wall-time ratio 1.70, 1.47, 1.39: 600 Hz is converged and meets <= 1.5.
MIN_PHYSICS_HZ = 600.0
#: The pilot runs at about this rate, on every round(rate_hz / CONTROL_HZ)-th sample (every 2nd
#: at the default 200 Hz): PX4's fixed-wing controllers run at 50-250 Hz, and it halves the
#: Python cost per JSBSim step.
CONTROL_HZ = 100.0
#: Blow-up guard: any state outside these bounds means the integration diverged.
MAX_SPEED_M_S = 150.0
MAX_HEIGHT_M = 5000.0

JSBSIM_VERSION: str = str(jsbsim.__version__)


class SimulationError(RuntimeError):
    """A JSBSim run that could not produce a trace (sweeps record it as a failed run)."""


class SimulationDiverged(SimulationError):  # noqa: N818 (name fixed by the contract)
    """The flight model produced NaN or a blown-up state."""


class SimulationTimeout(SimulationError):  # noqa: N818 (name fixed by the contract)
    """The run exceeded its wall-clock budget (``timeout_s``)."""


# Row layout of one recorded sample (JSBSim units; converted after the run).
_STATE_PROPS: tuple[str, ...] = (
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
_N_STATE = len(_STATE_PROPS)


class Session:
    """One fresh JSBSim instance of one airframe, with cached property node handles."""

    def __init__(self, af: Airframe, dt_s: float, randomseed: int) -> None:
        jsbsim.FGJSBBase().debug_lvl = 0
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.disable_output()
        fdm.set_aircraft_path(str(aircraft_dir()))
        if not fdm.load_model(af.model_name):
            raise SimulationError(f"JSBSim could not load model {af.model_name!r}")
        fdm.set_dt(dt_s)
        fdm["simulation/randomseed"] = float(randomseed)
        fdm["ic/h-agl-ft"] = 100.0
        fdm.run_ic()  # computes the mass properties (inertia/*) the planners read
        self.fdm = fdm
        self.af = af
        self.pm = fdm.get_property_manager()
        self.contact_prefix = [self._contact_prefix(i) for i in range(len(af.contact_names))]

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


@dataclass
class Plan:
    """How to fly one draw: initial state, pilot, and when to stop (s)."""

    init: InitialState
    pilot: ap.Pilot
    t_max_s: float  # hard end of the run
    after_stop_s: float  # the run ends this long after the vehicle stopped (inf: never early)
    preroll_s: float = 0.0  # settle on the ground before t = 0 (not recorded)
    t_throw_s: float = math.nan
    t_release_s: float = math.nan


def _course_rad(draw: ScenarioDraw, offset_key: str) -> float:
    return math.radians(draw.f("wind_from_deg") + draw.f(offset_key))


def _ground_init(sess: Session, yaw: float) -> InitialState:
    lowest = max(z for _x, _y, z in sess.contact_offsets_m())  # FRD: z down
    return InitialState(0.0, 0.0, lowest + 0.005, (0.0, 0.0, 0.0), 0.0, 0.0, yaw)


def _air_init(
    sess: Session,
    pilot: ap.Pilot,
    pos: tuple[float, float, float],
    course: float,
    va: float,
    gamma: float,
    wind: np.ndarray,
) -> InitialState:
    """Wings level on ``course`` at airspeed ``va``, flight path ``gamma`` (air-relative), in
    trim as far as the linear aero facts tell (the pilot's integrators start there too)."""
    af = sess.af
    alpha, de = ap.trim_guess(pilot.g, af.mass_kg, va, af.wing_area_m2)
    pilot.set_trim(alpha + gamma, de, pilot.g.trim_throttle, alpha)
    v_air = (va * math.cos(gamma) * math.cos(course), va * math.cos(gamma) * math.sin(course))
    v = (v_air[0] + wind[0], v_air[1] + wind[1], -va * math.sin(gamma))
    return InitialState(pos[0], pos[1], pos[2], v, 0.0, alpha + gamma, course)


def _plan_approach(sess: Session, draw: ScenarioDraw, dt: float, wind0: np.ndarray) -> Plan:
    af = sess.af
    gs_rad = math.radians(af.glide_slope_deg)
    course = _course_rad(draw, "crosswind_angle_deg")
    h0 = draw.f("start_height_m")
    along = -h0 / math.tan(gs_rad)
    va = draw.f("approach_speed_m_s")
    pilot = ap.ApproachPilot(
        ap.GAINS[af.name],
        dt,
        course_rad=course,
        glide_slope_rad=gs_rad,
        approach_speed_m_s=va,
        flare_height_m=af.flare_height_m,
        touchdown_sink_m_s=draw.f("touchdown_sink_m_s"),
        pitch_limits_rad=(
            math.radians(af.min_touchdown_pitch_deg + 1.0),
            math.radians(af.max_touchdown_pitch_deg - 2.0),
        ),
        wheels=bool(af.wheel_names),
    )
    pos = (along * math.cos(course), along * math.sin(course), h0)
    init = _air_init(sess, pilot, pos, course, va, -gs_rad, wind0)
    t_flight = -along / max(va - draw.f("wind_speed_m_s"), 3.0)
    return Plan(init, pilot, t_flight + 60.0, draw.f("ground_time_s"))


def motor_start_s(draw: ScenarioDraw) -> float:
    """When the motor runs up in a hand launch (s; inf = never).

    With launch detection on, PX4 idles the motor until its launch detector fires: the throw
    must exceed FW_LAUN_AC_THLD for FW_LAUN_AC_T (PX4 defaults, SPEC 4), then the motor waits
    the drawn delay (FW_LAUN_MOT_DEL-like). A weaker throw is never detected and the airframe
    glides (a real failed-launch mode). With detection off the pilot runs the motor up 1 s
    before the throw. The simulated autopilot uses PX4's defaults, not the swept parameters.
    """
    t_throw = draw.f("hold_duration_s")
    if not bool(draw["launch_detection_on"]):
        return t_throw - 1.0
    if draw.f("throw_accel_m_s2") <= LAUNCH_ACCEL_THRESHOLD_M_S2:
        return math.inf
    return t_throw + LAUNCH_ACCEL_TIME_S + draw.f("motor_delay_s")


def _plan_hand_launch(sess: Session, draw: ScenarioDraw, dt: float, wind0: np.ndarray) -> Plan:
    af = sess.af
    heading = math.radians(draw.f("wind_from_deg"))
    t_throw = draw.f("hold_duration_s")
    t_release = t_throw + draw.f("throw_duration_s")
    t_motor = motor_start_s(draw)
    jx, jy, jz = (sess.get(f"inertia/i{a}{a}-slugs_ft2") * SLUGFT2_KGM2 for a in "xyz")
    plan = ap.Throw(
        mass_kg=sess.get("inertia/mass-slugs") * SLUG_KG,
        heading_rad=heading,
        t_throw_s=t_throw,
        throw_duration_s=draw.f("throw_duration_s"),
        throw_accel_m_s2=draw.f("throw_accel_m_s2"),
        t_motor_s=t_motor,
        handling_mode=str(draw["handling_mode"]),
        intensity=draw.f("handling_intensity"),
        runup_speed_m_s=runup_speed_m_s(draw.values),
        release_pitch_rad=math.radians(draw.f("release_pitch_deg")),
        stall_speed_m_s=af.stall_speed_m_s,
        cruise_speed_m_s=af.cruise_speed_m_s,
        safe_height_m=25.0,
        max_throttle=af.max_throttle,
        inertia_kg_m2=(jx, jy, jz),
        wing_area_m2=af.wing_area_m2,
    )
    h0 = 1.5
    pilot = ap.HandLaunchPilot(ap.GAINS[af.name], dt, plan, h0)
    init = InitialState(0.0, 0.0, h0, (0.0, 0.0, 0.0), 0.0, plan.release_pitch_rad, heading)
    t_max = t_release + draw.f("flight_time_s")
    return Plan(init, pilot, t_max, 5.0, t_throw_s=t_throw, t_release_s=t_release)


def _plan_loiter(sess: Session, draw: ScenarioDraw, dt: float, wind0: np.ndarray) -> Plan:
    af = sess.af
    course = _course_rad(draw, "course_rel_wind_deg")
    va = draw.f("loiter_airspeed_m_s")
    h0 = draw.f("start_height_m")
    pilot = ap.LoiterPilot(
        ap.GAINS[af.name],
        dt,
        course_rad=course,
        airspeed_m_s=va,
        start_height_m=h0,
        descent_rate_m_s=draw.f("descent_rate_m_s"),
    )
    gamma = -math.asin(min(draw.f("descent_rate_m_s") / va, 0.3))
    init = _air_init(sess, pilot, (0.0, 0.0, h0), course, va, gamma, wind0)
    return Plan(init, pilot, draw.f("duration_s"), math.inf)


def _plan_ground_wind(sess: Session, draw: ScenarioDraw, dt: float, wind0: np.ndarray) -> Plan:
    af = sess.af
    pilot = ap.ParkedPilot(ap.GAINS[af.name], dt, wheels=bool(af.wheel_names))
    init = _ground_init(sess, _course_rad(draw, "crosswind_angle_deg"))
    return Plan(init, pilot, draw.f("duration_s"), math.inf, preroll_s=3.0)


_PLANNERS: dict[str, Callable[[Session, ScenarioDraw, float, np.ndarray], Plan]] = {
    "approach": _plan_approach,
    "hand_launch": _plan_hand_launch,
    "loiter": _plan_loiter,
    "ground_wind": _plan_ground_wind,
}


def mean_wind_ned_m_s(draw: ScenarioDraw) -> np.ndarray:
    """Mean wind (NED, air moving towards) from the drawn speed and from-direction."""
    w, frm = draw.f("wind_speed_m_s"), math.radians(draw.f("wind_from_deg"))
    return np.array([-w * math.cos(frm), -w * math.sin(frm), 0.0])


def gust_series_m_s(draw: ScenarioDraw, n: int, rate_hz: float) -> np.ndarray:
    """Discrete 1-cosine gusts along the mean wind, ``(n,)`` m/s at the sample rate.

    Gusts last 1-3 s with amplitude 0.5-1 x ``gust_amplitude_m_s``, separated by exponential
    gaps of mean ``gust_period_s`` (seeded stream "gusts").
    """
    amp = draw.f("gust_amplitude_m_s")
    out = np.zeros(n)
    if amp <= 0.0 or n == 0:
        return out
    g = seeding.rng(draw.seed, draw.airframe, draw.scenario, draw.draw_index, "gusts")
    t = np.arange(n) / rate_hz
    period = draw.f("gust_period_s")
    t0 = float(g.uniform(0.0, period))
    while t0 < t[-1]:
        dur = float(g.uniform(1.0, 3.0))
        a = amp * float(g.uniform(0.5, 1.0))
        sel = (t >= t0) & (t < t0 + dur)
        out[sel] += a * 0.5 * (1.0 - np.cos(2.0 * np.pi * (t[sel] - t0) / dur))
        t0 += dur + float(g.exponential(period))
    return out


def _initialise(sess: Session, init: InitialState) -> None:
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


def _set_environment(sess: Session, draw: ScenarioDraw, wind0: np.ndarray) -> None:
    """Wind (after run_ic, SPEC 12.5), turbulence and surface friction."""
    sess.set("atmosphere/wind-north-fps", wind0[0] / FT_M)
    sess.set("atmosphere/wind-east-fps", wind0[1] / FT_M)
    sess.set("atmosphere/wind-down-fps", 0.0)
    if bool(draw.values.get("turbulence_on", False)) and draw.f("wind_speed_m_s") > 0.0:
        sess.set("atmosphere/turb-type", 3.0)  # Milspec (Dryden); below 1000 ft: on/off
        sess.set(
            "atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps",
            draw.f("wind_speed_m_s") / FT_M,
        )
        sess.set("atmosphere/turbulence/milspec/severity", 3.0)
    else:
        sess.set("atmosphere/turb-type", 0.0)
    af = sess.af
    sess.set("ground/static-friction-factor", draw.f("mu_sliding") / af.sliding_mu_model)
    if af.wheel_names and math.isfinite(draw.f("mu_rolling")):
        for i in af.wheel_indices:
            sess.set(f"{sess.contact_prefix[i]}/rolling_friction_coeff", draw.f("mu_rolling"))


class _Commands:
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
        self.wind_n = sess.setter("atmosphere/wind-north-fps")
        self.wind_e = sess.setter("atmosphere/wind-east-fps")

    def write(self, p: ap.Pilot) -> None:
        s = self.set
        s[0](p.throttle)
        s[1](p.elevator)
        s[2](p.aileron)
        if self.has[3]:
            s[3](p.rudder)
        if self.has[4]:
            s[4](p.brake)
            s[5](p.brake)

    def write_hand(self, p: ap.Pilot) -> None:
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


@dataclass
class _Recording:
    rows: list[list[float]]
    n_contacts: int
    t_stopped_s: float


def _fly(
    sess: Session,
    plan: Plan,
    wind0: np.ndarray,
    gust: np.ndarray,
    steps: tuple[int, int],
    rate_hz: float,
    timeout_s: float | None,
) -> _Recording:
    """The loop, once per sample: record, every ``div``-th sample the pilot and its commands,
    then ``sub`` JSBSim steps (``steps = (sub, div)``)."""
    sub, div = steps
    k = len(sess.af.contact_names)
    getters = [sess.getter(n) for n in _STATE_PROPS]
    getters += [sess.getter(f"{pre}/WOW") for pre in sess.contact_prefix]
    getters += [sess.getter(f"{pre}/AGL-ft") for pre in sess.contact_prefix]
    getters += [sess.getter(f"fwland/load-{name}-n") for name in sess.af.contact_names]
    cmd = _Commands(sess)
    run = sess.fdm.run
    pilot = plan.pilot
    st = ap.State()
    dt = 1.0 / rate_hz
    wow = slice(_N_STATE, _N_STATE + k)
    agl = slice(_N_STATE + k, _N_STATE + 2 * k)
    w_hat = wind0[:2] / max(float(np.hypot(*wind0[:2])), 1e-9)
    wn = (wind0[0] + gust * w_hat[0]) / FT_M
    we = (wind0[1] + gust * w_hat[1]) / FT_M
    gusty = bool(np.any(gust != 0.0))
    deadline = math.inf if timeout_s is None else time.perf_counter() + timeout_s
    rows: list[list[float]] = []
    t_end, t_rest, rest_since = plan.t_max_s, math.nan, math.nan
    hand_live = True
    # Prime: forces of sample 0 already include the pilot's first commands (the hand).
    _observe([g() for g in getters], st, 0.0, wow, agl)
    pilot.update(st)
    cmd.write(pilot)
    cmd.write_hand(pilot)
    sess.fdm.suspend_integration()
    run()
    sess.fdm.resume_integration()
    update = pilot.update
    append = rows.append
    max_h_ft, max_v_fps = MAX_HEIGHT_M / FT_M, MAX_SPEED_M_S / FT_M
    for i in range(len(gust)):
        row = [g() for g in getters]
        append(row)
        t = i * dt
        if not (-16.0 < row[2] < max_h_ft and row[3] < max_v_fps):  # NaN fails too
            raise SimulationDiverged(
                f"{sess.af.name}: state blew up at t = {t:.3f} s "
                f"(height {row[2] * FT_M} m, airspeed {row[3] * FT_M} m/s)"
            )
        if i % div == 0:
            # _observe() inlined: this is the simulator's Python cost per control step.
            st.t_s = t
            st.north_m = row[0] * R_MERIDIAN_M
            st.east_m = row[1] * R_PRIME_M
            st.h_m = row[2] * FT_M
            st.h_lc_m = min(row[agl]) * FT_M
            st.va = row[3] * FT_M
            st.vn, st.ve, st.vd = row[7] * FT_M, row[8] * FT_M, row[9] * FT_M
            st.p, st.q, st.r, st.phi, st.theta, st.psi = row[16:22]
            st.alpha = row[4]
            st.on_ground = on_ground = max(row[wow]) > 0.0
            update(st)
            cmd.write(pilot)
            if hand_live:
                cmd.write_hand(pilot)
                hand_live = pilot.held
            # The run ends a while after the vehicle has stopped (SPEC 7's rest without the
            # rate test: a light wing rocking on its contacts in turbulence may never rest).
            if on_ground and not pilot.held and _stopped(st):
                if math.isnan(rest_since):
                    rest_since = t
                if math.isnan(t_rest) and t - rest_since >= REST_HOLD_S - 1e-9:
                    t_rest = t
                    t_end = min(t_end, t + plan.after_stop_s)
            else:
                rest_since = math.nan
            if t >= t_end - 1e-9:
                break
        if gusty:
            cmd.wind_n(wn[i])
            cmd.wind_e(we[i])
        for _ in range(sub):
            run()
        if time.perf_counter() > deadline:
            raise SimulationTimeout(
                f"{sess.af.name}: over {timeout_s} s wall clock at t = {t:.1f} s"
            )
    return _Recording(rows, k, t_rest)


def _observe(row: list[float], st: ap.State, t: float, wow: slice, agl: slice) -> bool:
    """Fill the pilot's state from one recorded row (SI); returns on_ground."""
    st.t_s = t
    st.north_m = row[0] * R_MERIDIAN_M
    st.east_m = row[1] * R_PRIME_M
    st.h_m = row[2] * FT_M
    st.h_lc_m = min(row[agl]) * FT_M
    st.va = row[3] * FT_M
    st.vn, st.ve, st.vd = row[7] * FT_M, row[8] * FT_M, row[9] * FT_M
    st.p, st.q, st.r = row[16], row[17], row[18]
    st.phi, st.theta, st.psi = row[19], row[20], row[21]
    st.alpha = row[4]
    st.on_ground = max(row[wow]) > 0.0
    return st.on_ground


def _stopped(st: ap.State) -> bool:
    return st.vn * st.vn + st.ve * st.ve < REST_GROUNDSPEED_M_S**2 and abs(st.vd) < REST_VZ_M_S


def _rotate_body_to_ned(
    f: np.ndarray, phi: np.ndarray, theta: np.ndarray, psi: np.ndarray
) -> np.ndarray:
    """Rotate body vectors ``(n, 3)`` to NED with 3-2-1 Euler angles ``(n,)``."""
    cf, sf, ct, s_t, cp, sp = (
        np.cos(phi),
        np.sin(phi),
        np.cos(theta),
        np.sin(theta),
        np.cos(psi),
        np.sin(psi),
    )
    x, y, z = f[:, 0], f[:, 1], f[:, 2]
    n = ct * cp * x + (sf * s_t * cp - cf * sp) * y + (cf * s_t * cp + sf * sp) * z
    e = ct * sp * x + (sf * s_t * sp + cf * cp) * y + (cf * s_t * sp - sf * cp) * z
    d = -s_t * x + sf * ct * y + cf * ct * z
    return np.stack([n, e, d], axis=1)


def first_rest_s(t: np.ndarray, rest: np.ndarray, hold_s: float = REST_HOLD_S) -> float:
    """First time at which ``rest`` has been true for ``hold_s`` (SPEC 7), nan if never."""
    start = math.nan
    for i in np.flatnonzero(rest):
        if i == 0 or not rest[i - 1]:
            start = t[i]
        if t[i] - start >= hold_s - 1e-9:
            return float(t[i])
    return math.nan


def _hand_times(plan: Plan) -> tuple[float, float]:
    """Throw and release times as flown (the control step at which the forces switched)."""
    p = plan.pilot
    if isinstance(p, ap.HandLaunchPilot):
        return p.t_throw_flown_s, p.t_release_flown_s
    return math.nan, math.nan


def _first_after(mask: np.ndarray, after: np.ndarray) -> int:
    """Index of the first True of ``mask`` that has a True of ``after`` before it, else -1."""
    seen = np.cumsum(after) > 0
    prior = np.concatenate([[False], seen[:-1]])
    idx = np.flatnonzero(mask & prior)
    return int(idx[0]) if idx.size else -1


def _build_trace(
    draw: ScenarioDraw,
    plan: Plan,
    rec: _Recording,
    rate_hz: float,
    g_m_s2: float,
    mass_kg: float,
    sub: int,
) -> Trace:
    data = np.asarray(rec.rows, dtype=np.float64)
    n, k = data.shape[0], rec.n_contacts
    t = np.arange(n) / rate_hz
    col = {name: data[:, i] for i, name in enumerate(_STATE_PROPS)}
    fb = data[:, 13:16] * (LBF_N / mass_kg)
    phi, theta, psi = col["attitude/phi-rad"], col["attitude/theta-rad"], col["attitude/psi-rad"]
    a_ned = _rotate_body_to_ned(fb, phi, theta, psi)
    a_ned[:, 2] += g_m_s2
    on_ground = data[:, _N_STATE : _N_STATE + k].max(axis=1) > 0.0
    t_throw, t_release = _hand_times(plan)
    held = t < t_release if math.isfinite(t_release) else np.zeros(n, bool)
    airborne = ~on_ground & ~held
    v = data[:, 7:10] * FT_M
    rates = data[:, 16:19]
    rest = (
        (np.hypot(v[:, 0], v[:, 1]) < REST_GROUNDSPEED_M_S)
        & (np.abs(v[:, 2]) < REST_VZ_M_S)
        & (np.abs(rates).max(axis=1) < REST_RATE_RAD_S)
        & on_ground
        & ~held
    )
    i_td = _first_after(on_ground, airborne)
    pilot = plan.pilot
    fields: dict[str, Any] = {
        "t_s": t,
        "north_m": col["position/lat-geod-rad"] * R_MERIDIAN_M,
        "east_m": col["position/long-gc-rad"] * R_PRIME_M,
        "height_agl_m": col["position/h-agl-ft"] * FT_M,
        "lowest_contact_agl_m": data[:, _N_STATE + k : _N_STATE + 2 * k].min(axis=1) * FT_M,
        "airspeed_true_m_s": col["velocities/vtrue-fps"] * FT_M,
        "alpha_rad": col["aero/alpha-rad"],
        "beta_rad": col["aero/beta-rad"],
        "air_density_kg_m3": col["atmosphere/rho-slugs_ft3"] * SLUG_FT3_KG_M3,
        "v_north_m_s": v[:, 0],
        "v_east_m_s": v[:, 1],
        "v_down_m_s": v[:, 2],
        "wind_north_m_s": data[:, 10] * FT_M,
        "wind_east_m_s": data[:, 11] * FT_M,
        "wind_down_m_s": data[:, 12] * FT_M,
        "f_x_m_s2": fb[:, 0],
        "f_y_m_s2": fb[:, 1],
        "f_z_m_s2": fb[:, 2],
        "a_north_m_s2": a_ned[:, 0],
        "a_east_m_s2": a_ned[:, 1],
        "a_down_m_s2": a_ned[:, 2],
        "p_rad_s": rates[:, 0],
        "q_rad_s": rates[:, 1],
        "r_rad_s": rates[:, 2],
        "roll_rad": phi,
        "pitch_rad": theta,
        "yaw_rad": psi,
        "throttle_cmd": col["fcs/throttle-cmd-norm"],
        "on_ground": on_ground,
        "held": held,
        "airborne": airborne,
        "armed": np.ones(n, bool),
        "contact_load_n": data[:, _N_STATE + 2 * k : _N_STATE + 3 * k],
        "contact_names": draw_contacts(draw),
    }
    failed = bool(getattr(pilot, "failed", False))
    trace = Trace(
        **fields,
        t_touchdown_s=float(t[i_td]) if i_td >= 0 else math.nan,
        t_rest_s=first_rest_s(t, rest),
        t_throw_s=t_throw,
        t_release_s=t_release,
        failed_launch=failed,
        meta={},
    )
    meta = _meta(draw, trace, rate_hz, sub, i_td)
    meta["t_stopped_s"] = rec.t_stopped_s
    return trace.replace(meta=meta)


def draw_contacts(draw: ScenarioDraw) -> tuple[str, ...]:
    """Contact names of the draw's airframe (``gear/unit[i]`` order)."""
    return get_airframe(draw.airframe).contact_names


def _meta(draw: ScenarioDraw, tr: Trace, rate_hz: float, sub: int, i_td: int) -> dict[str, Any]:
    """Provenance and a few measured facts of the flight (JSON-serialisable)."""
    hand = draw.scenario == "hand_launch"
    meta: dict[str, Any] = {
        "airframe": draw.airframe,
        "scenario": draw.scenario,
        "seed": draw.seed,
        "draw_index": draw.draw_index,
        "draw": dict(draw.values),
        "jsbsim_version": JSBSIM_VERSION,
        "rate_hz": rate_hz,
        "physics_rate_hz": rate_hz * sub,
        "control_rate_hz": rate_hz / max(1, round(rate_hz / CONTROL_HZ)),
        "launch_detection_on": bool(draw.values.get("launch_detection_on", False)) and hand,
        "auto_takeoff": hand,
        "airspeed_sensor_failed": bool(draw.values.get("airspeed_sensor_failed", False)),
        "max_height_agl_m": float(tr.height_agl_m.max()),
    }
    if i_td >= 0:
        gs = tr.groundspeed_m_s
        meta.update(
            touchdown_sink_m_s=float(tr.v_down_m_s[max(i_td - 1, 0)]),
            touchdown_pitch_deg=math.degrees(float(tr.pitch_rad[i_td])),
            touchdown_roll_deg=math.degrees(float(tr.roll_rad[i_td])),
            touchdown_groundspeed_m_s=float(gs[i_td]),
            touchdown_airspeed_m_s=float(tr.airspeed_true_m_s[i_td]),
        )
        i_stop = i_td + int(np.argmax(gs[i_td:] < REST_GROUNDSPEED_M_S))
        if gs[i_stop] < REST_GROUNDSPEED_M_S:
            meta["slide_distance_m"] = float(
                math.hypot(
                    tr.north_m[i_stop] - tr.north_m[i_td], tr.east_m[i_stop] - tr.east_m[i_td]
                )
            )
    if hand:
        meta["motor_start_s"] = motor_start_s(draw)
    if hand and math.isfinite(tr.t_release_s):
        i_rel = int(np.searchsorted(tr.t_s, tr.t_release_s))
        i_rel = min(i_rel, tr.n - 1)
        meta["release_airspeed_m_s"] = float(tr.airspeed_true_m_s[i_rel])
        meta["release_groundspeed_m_s"] = float(tr.groundspeed_m_s[i_rel])
        after = tr.airspeed_true_m_s[i_rel:]
        meta["min_airspeed_after_release_m_s"] = float(after.min()) if after.size else math.nan
        meta["max_alpha_after_release_deg"] = math.degrees(float(tr.alpha_rad[i_rel:].max()))
    return meta


def simulate(
    draw: ScenarioDraw, *, rate_hz: float = 200.0, timeout_s: float | None = None
) -> Trace:
    """Fly ``draw`` in a fresh JSBSim instance and return its trace sampled at ``rate_hz``.

    Deterministic: the same draw gives a bit-identical trace in any process. Raises
    :class:`SimulationDiverged` on NaN/blow-up and :class:`SimulationTimeout` when the wall
    clock exceeds ``timeout_s`` (None: no limit).
    """
    if not rate_hz >= 50.0:
        raise ValueError(f"rate_hz must be >= 50 Hz, got {rate_hz}")
    af = get_airframe(draw.airframe)
    physics_hz = max(1.0 / af.physics_dt_s, MIN_PHYSICS_HZ)
    sub = max(1, math.ceil(physics_hz / rate_hz - 1e-9))
    dt = 1.0 / rate_hz
    key = (draw.seed, draw.airframe, draw.scenario, draw.draw_index, "jsbsim")
    sess = Session(af, dt / sub, seeding.int_seed(*key))
    wind0 = mean_wind_ned_m_s(draw)
    div = max(1, round(rate_hz / CONTROL_HZ))
    plan = _PLANNERS[draw.scenario](sess, draw, dt * div, wind0)
    plan.pilot.va_min_m_s = 1.1 * af.stall_speed_m_s
    _initialise(sess, plan.init)
    _set_environment(sess, draw, wind0)
    for _ in range(round(plan.preroll_s * rate_hz * sub)):
        sess.fdm.run()
    n_max = math.ceil(plan.t_max_s * rate_hz) + 1
    gust = gust_series_m_s(draw, n_max, rate_hz)
    rec = _fly(sess, plan, wind0, gust, (sub, div), rate_hz, timeout_s)
    # JSBSim's gravitation minus the centrifugal term of Earth's rotation at the equator, so that
    # a vehicle at rest has zero kinematic acceleration (JSBSim integrates in the ECI frame).
    g_m_s2 = sess.get("accelerations/gravity-ft_sec2") * FT_M - EARTH_RATE_RAD_S**2 * R_PRIME_M
    mass_kg = sess.get("inertia/mass-slugs") * SLUG_KG
    return _build_trace(draw, plan, rec, rate_hz, g_m_s2, mass_kg, sub)
