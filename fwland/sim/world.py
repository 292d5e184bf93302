"""The world near the ground (docs/world.md): the mean wind profile, gusts and the surface-layer
turbulence below JSBSim's turbulence floor. Pure numpy and math (no jsbsim).

- **Mean wind.** The drawn ``wind_u10_m_s`` is the mean wind at the 10 m reference height (what a
  weather report gives). At height z it follows the neutral log law
  ``u(z) = u10 ln(z / z0) / ln(10 m / z0)`` (:func:`log_law_factor`), with the roughness length
  z0 drawn with the surface (:class:`fwland.sim.draws.Surface`). JSBSim evaluates it at the
  centre of gravity's height every physics step (the ``fwland world`` system,
  ``aircraft/systems/fwland_world.xml``); the pitot's own height is applied when the trace is
  recorded (:mod:`fwland.sim.record`).
- **Gusts.** Discrete 1-cosine gusts along the mean wind (:func:`gust_series_m_s`), given at the
  10 m reference and scaled by the same log-law factor as the mean.
- **Turbulence.** Above 20 ft JSBSim's Milspec (Dryden, MIL-F-8785C) model, driven by the
  log-law wind at 20 ft; JSBSim clamps its height functions at 10 ft, so below that fwland
  supplies its own surface-layer turbulence (:class:`SurfaceTurbulence`): sigma_u = 2.5 u*,
  sigma_v = 1.9 u*, sigma_w = 1.25 u* with the friction velocity u* = 0.4 u10 / ln(10 m / z0)
  (Panofsky and Dutton 1984, ch. 7), and MIL-F-8785C's low-altitude scale lengths continued below
  10 ft (``L_w = z``, ``L_u = z / (0.177 + 0.000823 z)^1.2``, z in ft; Yeager 1998, NASA
  CR-206937), i.e. proportional to the height. Between 10 and 20 ft the two cross-fade with
  weights whose squares add to one (:func:`turbulence_weights`).
"""

from __future__ import annotations

import math

import numpy as np

from fwland.core import seeding
from fwland.core.trace import RunKey
from fwland.sim.draws import Wind

FT_M = 0.3048
#: Height of the drawn mean wind (m): the 10 m of weather reports (WMO standard exposure).
REFERENCE_HEIGHT_M = 10.0
#: von Karman constant.
KARMAN = 0.4
#: Surface-layer turbulence intensities per u* (neutral, flat terrain; Panofsky and Dutton 1984).
SIGMA_U_PER_USTAR = 2.5
SIGMA_V_PER_USTAR = 1.9
SIGMA_W_PER_USTAR = 1.25
#: JSBSim's Milspec model clamps its height functions at 10 ft (FGWinds::Turbulence); fwland's
#: own turbulence takes over below this height and is faded out by the upper one.
JSBSIM_TURBULENCE_FLOOR_M = 10.0 * FT_M
TURBULENCE_FADE_TOP_M = 20.0 * FT_M
#: Heights and speeds below which the surface-layer scale lengths and time constants stop
#: shrinking (the log law is not meant for the first centimetres; a parked airframe's airspeed
#: can be ~0).
MIN_TURBULENCE_HEIGHT_M = 0.1
MIN_TURBULENCE_SPEED_M_S = 0.5


def log_law_factor(z_m: float, z0_m: float) -> float:
    """Mean wind at height ``z_m`` over the 10 m reference wind: ``ln(z/z0) / ln(10/z0)``
    (0 at and below z0)."""
    if z_m <= z0_m:
        return 0.0
    return math.log(z_m / z0_m) / math.log(REFERENCE_HEIGHT_M / z0_m)


def log_law_factors(z_m: np.ndarray, z0_m: float) -> np.ndarray:
    """:func:`log_law_factor` over an array of heights."""
    z = np.maximum(np.asarray(z_m, dtype=np.float64), z0_m)
    return np.asarray(np.log(z / z0_m) / math.log(REFERENCE_HEIGHT_M / z0_m), dtype=np.float64)


def friction_velocity_m_s(u10_m_s: float, z0_m: float) -> float:
    """u* of the neutral log law, ``0.4 u10 / ln(10 m / z0)`` (m/s)."""
    return KARMAN * u10_m_s / math.log(REFERENCE_HEIGHT_M / z0_m)


def wind_to_unit(wind: Wind) -> tuple[float, float]:
    """Unit vector (north, east) of the direction the air moves to."""
    frm = math.radians(wind.wind_from_deg)
    return -math.cos(frm), -math.sin(frm)


def mean_wind_ned_m_s(wind: Wind, z0_m: float, height_m: float) -> np.ndarray:
    """Mean wind (NED, air moving towards) at ``height_m`` above the ground."""
    u = wind.wind_u10_m_s * log_law_factor(height_m, z0_m)
    n, e = wind_to_unit(wind)
    return np.array([u * n, u * e, 0.0])


def turbulence_weights(height_m: float) -> tuple[float, float]:
    """(JSBSim's, fwland's own) turbulence weights at ``height_m``: (0, 1) below 10 ft, (1, 0)
    above 20 ft, in between ``(sqrt(s), sqrt(1 - s))`` so that independent intensities add up."""
    s = (height_m - JSBSIM_TURBULENCE_FLOOR_M) / (TURBULENCE_FADE_TOP_M - JSBSIM_TURBULENCE_FLOOR_M)
    s = 0.0 if s < 0.0 else 1.0 if s > 1.0 else s
    return math.sqrt(s), math.sqrt(1.0 - s)


def scale_lengths_m(height_m: float) -> tuple[float, float]:
    """MIL-F-8785C low-altitude turbulence scale lengths ``(L_u, L_w)`` (m) at ``height_m``,
    continued below JSBSim's 10 ft floor down to :data:`MIN_TURBULENCE_HEIGHT_M`."""
    h_ft = max(height_m, MIN_TURBULENCE_HEIGHT_M) / FT_M
    l_u_ft = h_ft / (0.177 + 0.000823 * h_ft) ** 1.2
    return l_u_ft * FT_M, h_ft * FT_M


class SurfaceTurbulence:
    """fwland's own surface-layer turbulence below JSBSim's floor, one sample at a time.

    Dryden-type first-order processes (the MIL-STD-1797A forms JSBSim's Milspec model uses,
    discretised exactly so that they stay stable at any step): along the mean wind u with time
    constant ``L_u / V``, lateral v and vertical w with ``L_u / 2V`` and ``L_w / 2V``, V the
    speed relative to the mean air (floored at :data:`MIN_TURBULENCE_SPEED_M_S`; the
    instantaneous airspeed would shorten the gusts and lengthen the lulls, biasing the mean).
    Stationary intensities sigma_u,v,w from u* (module docstring), constant with height. The
    white noise is the seeded stream ``surface_turbulence`` of the run, drawn once for the
    whole run (``n`` samples) so that a sample's value does not depend on where the run stops.
    """

    def __init__(self, wind: Wind, z0_m: float, key: RunKey, n: int, dt_s: float) -> None:
        u_star = friction_velocity_m_s(wind.wind_u10_m_s, z0_m)
        self.sigma = (
            SIGMA_U_PER_USTAR * u_star,
            SIGMA_V_PER_USTAR * u_star,
            SIGMA_W_PER_USTAR * u_star,
        )
        self.to_n, self.to_e = wind_to_unit(wind)
        g = seeding.rng(key.seed, key.airframe, key.scenario, key.draw_index, "surface_turbulence")
        white = g.standard_normal((max(n, 1), 3))
        self.white = white.tolist()  # Python floats: this runs once per sample
        self.dt = dt_s
        self.state = [s * w for s, w in zip(self.sigma, self.white[0], strict=True)]

    def step(self, i: int, height_m: float, speed_m_s: float) -> tuple[float, float, float]:
        """Advance to sample ``i`` at ``height_m`` and speed relative to the mean air; returns
        (north, east, down) m/s of the turbulence (before the height weight)."""
        h_ft = (height_m if height_m > MIN_TURBULENCE_HEIGHT_M else MIN_TURBULENCE_HEIGHT_M) / FT_M
        l_u = h_ft / (0.177 + 0.000823 * h_ft) ** 1.2 * FT_M  # scale_lengths_m, inlined
        l_w = h_ft * FT_M
        k = self.dt * (
            speed_m_s if speed_m_s > MIN_TURBULENCE_SPEED_M_S else MIN_TURBULENCE_SPEED_M_S
        )
        x = self.state
        w = self.white[i]
        su, sv, sw = self.sigma
        phi = math.exp(-k / l_u)
        x[0] = phi * x[0] + su * math.sqrt(1.0 - phi * phi) * w[0]
        phi = math.exp(-2.0 * k / l_u)
        x[1] = phi * x[1] + sv * math.sqrt(1.0 - phi * phi) * w[1]
        phi = math.exp(-2.0 * k / l_w)
        x[2] = phi * x[2] + sw * math.sqrt(1.0 - phi * phi) * w[2]
        u, lat = x[0], x[1]
        # u along the wind, v to its right (90 deg clockwise seen from above), w down
        return u * self.to_n - lat * self.to_e, u * self.to_e + lat * self.to_n, x[2]


def gust_series_m_s(wind: Wind, key: RunKey, n: int, rate_hz: float) -> np.ndarray:
    """Discrete 1-cosine gusts along the mean wind at the 10 m reference, ``(n,)`` m/s at the
    sample rate (the loop scales them by the log-law factor of the current height).

    Gusts last 1-3 s with amplitude 0.5-1 x ``gust_amplitude_m_s``, separated by exponential
    gaps of mean ``gust_period_s`` (seeded stream "gusts" of the run ``key``).
    """
    amp = wind.gust_amplitude_m_s
    out = np.zeros(n)
    if amp <= 0.0 or n == 0:
        return out
    g = seeding.rng(key.seed, key.airframe, key.scenario, key.draw_index, "gusts")
    t = np.arange(n) / rate_hz
    period = wind.gust_period_s
    t0 = float(g.uniform(0.0, period))
    while t0 < t[-1]:
        dur = float(g.uniform(1.0, 3.0))
        a = amp * float(g.uniform(0.5, 1.0))
        sel = (t >= t0) & (t < t0 + dur)
        out[sel] += a * 0.5 * (1.0 - np.cos(2.0 * np.pi * (t[sel] - t0) / dur))
        t0 += dur + float(g.exponential(period))
    return out
