"""The world near the ground: mean wind and 1-cosine gusts along it (SPEC 7). Pure numpy.

The wind is drawn per run (:class:`fwland.sim.draws.Wind`); turbulence is JSBSim's Milspec
model, switched on by :func:`fwland.sim.session.set_environment`.
"""

from __future__ import annotations

import math

import numpy as np

from fwland.core import seeding
from fwland.core.trace import RunKey
from fwland.sim.draws import Wind


def mean_wind_ned_m_s(wind: Wind) -> np.ndarray:
    """Mean wind (NED, air moving towards) from the drawn speed and from-direction."""
    w, frm = wind.wind_speed_m_s, math.radians(wind.wind_from_deg)
    return np.array([-w * math.cos(frm), -w * math.sin(frm), 0.0])


def gust_series_m_s(wind: Wind, key: RunKey, n: int, rate_hz: float) -> np.ndarray:
    """Discrete 1-cosine gusts along the mean wind, ``(n,)`` m/s at the sample rate.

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
