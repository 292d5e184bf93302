"""Flight-like detector inputs with their truth, for the margin property tests.

Three kinds of run, built from phases whose sensor levels are drawn near the detector's
thresholds so that every bad event happens at some settings and not at others:

- ``approach``: airborne from the start (slow, low-groundspeed stretches in between), a
  touchdown, a slide with shocks, rest on the ground (wind on the pitot);
- ``hand``: held (wind on the pitot, handling shocks), a throw, release, climb-out with slow
  stretches; optionally with the launch clamp requested while held;
- ``ground``: parked in gusty wind.

Not physics: only the shapes the detector's filters and the metrics' truth care about.
:func:`messy_case` puts a random truth on the detector property tests' generated traces
(NaN/inf, validity dropouts, stale local position, arming toggles, clamps), where feedback
through auto-disarm, re-arming and the clamp is everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fwland.core.params import ParamSet, make_params
from fwland.detector.inputs import DetectorInputs
from fwland.metrics.truth import Truth
from tests.helpers import Knobs, make_trace

KINDS = ("approach", "hand", "ground")


@dataclass(frozen=True)
class Case:
    inputs: DetectorInputs
    truth: Truth
    kind: str


def _bumps(g: np.random.Generator, n: int, count: int, length: int, depth: float) -> np.ndarray:
    """Smooth dips of random position/length (0..depth)."""
    out = np.zeros(n)
    for _ in range(count):
        k0 = int(g.integers(0, max(n, 1)))
        m = int(g.integers(length // 2, length * 2 + 1))
        k1 = min(n, k0 + m)
        if k1 > k0:
            out[k0:k1] = np.maximum(out[k0:k1], depth * np.sin(np.linspace(0, np.pi, k1 - k0)))
    return out


def make_case(seed: int, kind: str, rate_hz: float = 100.0, jitter: bool = False) -> Case:
    g = np.random.default_rng(seed)
    n = int(g.integers(600, 1400))
    dt = np.full(n, 1.0 / rate_hz)
    if jitter:
        dt *= g.uniform(0.7, 1.3, n)
    t = np.cumsum(dt) + g.uniform(0, 5)
    ks = np.arange(n)
    noise = g.uniform(0.3, 1.5)
    as_m, vx, vz, acc = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    air = np.zeros(n, bool)
    held = np.zeros(n, bool)
    ground = np.zeros(n, bool)
    ev: dict[str, float] = {}
    launch = np.zeros(n, bool)
    cruise = g.uniform(9.0, 14.0)
    wind = g.uniform(0.0, 6.0)
    if kind == "approach":
        td = int(n * g.uniform(0.45, 0.7))
        slide = int(g.integers(50, 250))
        air[:td] = True
        ground[td:] = True
        dips = _bumps(g, td, int(g.integers(0, 4)), 150, cruise - g.uniform(2.0, 7.0))
        as_m[:td] = cruise - dips
        vx[:td] = cruise - wind - dips * g.uniform(0.5, 1.2)
        vz[:td] = g.uniform(0.2, 1.5) + 0.5 * np.sin(ks[:td] / 40.0)
        acc[:td] = g.uniform(0.5, 3.0) + _bumps(g, td, 3, 20, g.uniform(0, 10))
        decay = np.clip(1 - (ks[td:] - td) / slide, 0, 1)
        as_m[td:] = as_m[td - 1] * decay + wind * g.uniform(0.2, 0.9)
        vx[td:] = vx[td - 1] * decay
        vz[td:] = 0.3 * decay
        acc[td:] = 1.0 + decay * g.uniform(2, 12) * (g.random(n - td) < 0.3)
        ev["t_touchdown_s"] = float(t[td])
        ev["t_rest_s"] = float(t[min(n - 1, td + slide)])
    elif kind == "hand":
        thr = int(n * g.uniform(0.25, 0.5))
        rel = thr + int(g.integers(10, 30))
        held[:rel] = True
        air[rel:] = True
        as_m[:thr] = wind * g.uniform(0.3, 1.0) + _bumps(g, thr, 2, 60, g.uniform(0, 6))
        vx[:thr] = _bumps(g, thr, 2, 80, g.uniform(0, 4))
        vz[:thr] = _bumps(g, thr, 2, 40, g.uniform(0, 1.5))
        acc[:thr] = g.uniform(0.2, 2.0) + _bumps(g, thr, int(g.integers(0, 5)), 15, 12.0)
        ramp = np.linspace(0, 1, rel - thr)
        as_m[thr:rel] = as_m[thr - 1] + ramp * cruise
        vx[thr:rel] = ramp * (cruise - wind)
        acc[thr:rel] = 30.0
        m = n - rel
        dips = _bumps(g, m, int(g.integers(0, 3)), 150, cruise - g.uniform(2.0, 7.0))
        as_m[rel:] = cruise - dips
        vx[rel:] = cruise - wind - dips * g.uniform(0.5, 1.2)
        vz[rel:] = g.uniform(0.2, 2.0) + 0.3 * np.sin(ks[rel:] / 30.0)
        acc[rel:] = g.uniform(0.5, 3.0) + _bumps(g, m, 2, 20, g.uniform(0, 10))
        ev["t_throw_s"] = float(t[thr])
        ev["t_release_s"] = float(t[rel])
        if g.random() < 0.3:
            launch[: thr + 3] = True
    else:
        ground[:] = True
        gust = _bumps(g, n, int(g.integers(1, 6)), 100, g.uniform(0, 8))
        as_m[:] = wind * g.uniform(0.2, 0.8) + gust
        acc[:] = g.uniform(0.1, 1.5) + 0.2 * gust
        vx[:] = 0.05
        ev["t_rest_s"] = float(t[int(g.integers(0, n // 3))])
    armed = np.ones(n, bool)
    cols: dict[str, Any] = {
        "t_s": t,
        "armed": armed,
        "vx_m_s": vx + g.normal(0, 0.1 * noise, n),
        "vy_m_s": g.normal(0, 0.3 * noise, n),
        "vz_m_s": vz + g.normal(0, 0.1 * noise, n),
        "airspeed_m_s": as_m + g.normal(0, noise, n),
        "ax_m_s2": acc + g.normal(0, 0.5 * noise, n),
        "ay_m_s2": g.normal(0, 0.5 * noise, n),
        "az_m_s2": np.full(n, -9.81),
        "wx_rad_s": g.normal(0, 0.02, n),
        "wy_rad_s": g.normal(0, 0.02, n),
        "wz_rad_s": g.normal(0, 0.02, n),
        "launch_waiting": launch,
    }
    if g.random() < 0.25:  # airspeed dropouts: F_as reset, VEL_XY_MAX x 0.7
        cols["airspeed_valid"] = ~_bumps(g, n, 2, 100, 1.0).astype(bool)
    inputs = DetectorInputs.from_columns(cols)
    return Case(inputs, _truth(t, ground, held, air, ev), kind)


def _truth(
    t: np.ndarray, ground: np.ndarray, held: np.ndarray, air: np.ndarray, ev: dict[str, float]
) -> Truth:
    nan = float("nan")
    return Truth(
        t_s=t,
        on_ground=ground,
        held=held,
        airborne=air & ~held,
        t_touchdown_s=ev.get("t_touchdown_s", nan),
        t_rest_s=ev.get("t_rest_s", nan),
        t_throw_s=ev.get("t_throw_s", nan),
        t_release_s=ev.get("t_release_s", nan),
    )


def random_point(g: np.random.Generator, profile: str = "px4-1.18") -> ParamSet:
    values = {
        "LNDFW_AIRSPD_MAX": float(g.uniform(3.0 if profile == "px4-1.18" else 4.0, 11.0)),
        "LNDFW_XYACC_MAX": float(g.uniform(2.0, 12.0 if profile == "px4-1.18" else 10.0)),
        "LNDFW_VEL_XY_MAX": float(g.uniform(1.0, 9.0)),
        "LNDFW_VEL_Z_MAX": float(g.uniform(0.3, 3.0)),
        "COM_DISARM_LAND": float(g.choice([-1.0, 0.3, 1.0, 2.0])),
    }
    if profile == "px4-1.18":
        values["LNDFW_TRIG_TIME"] = float(g.uniform(0.1, 2.0))
    else:
        values["LNDFW_VEL_Z_MAX"] = float(g.uniform(5.0, 8.0))
    return make_params(profile, values)


def messy_case(seed: int) -> Case:
    """A generated detector trace (tests/helpers.py) with a random
    truth: airborne then on the ground, held then airborne, or ground-air-ground."""
    g = np.random.default_rng(seed)
    knobs = Knobs(
        seed=seed,
        n=int(g.integers(300, 900)),
        rate_hz=100.0,
        jitter=bool(g.random() < 0.5),
        nan_rate=float(g.choice([0.0, 0.0, 0.003])),
        invalid_rate=float(g.choice([0.0, 0.05, 0.3])),
        arm_toggles=int(g.integers(0, 3)),
        stale=bool(g.random() < 0.5),
        clamps=bool(g.random() < 0.5),
        block_len=float(g.choice([15.0, 60.0, 200.0])),
        flight=bool(g.random() < 0.7),
    )
    inputs = make_trace(knobs)
    n, t = inputs.n, inputs.t_s
    air, held, ground = (np.zeros(n, bool) for _ in range(3))
    a, b = sorted(int(x) for x in g.integers(0, n, 2))
    ev: dict[str, float] = {}
    layout = int(g.integers(0, 3))
    if layout == 1:
        held[:b] = True
        air[b:] = True
        if b >= 5:
            ev = {"t_throw_s": float(t[b - 5]), "t_release_s": float(t[b])}
    else:
        start = 0 if layout == 0 else a
        air[start:b] = True
        ground[:start] = True
        ground[b:] = True
        if b < n:
            ev = {"t_touchdown_s": float(t[b]), "t_rest_s": float(t[min(n - 1, b + 40)])}
    return Case(inputs, _truth(t, ground, held, air, ev), "messy")
