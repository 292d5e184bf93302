"""Synthetic Traces for the sensor/estimation/inputs tests (no JSBSim), and their own check."""

from __future__ import annotations

from typing import Any

import numpy as np

from fwland.core.trace import FLOAT_COLUMNS, Trace
from fwland.sensing.sensors import G_M_S2


def synthetic_trace(
    t_s: np.ndarray, tas_m_s: np.ndarray, *, meta: dict[str, Any] | None = None, **cols: Any
) -> Trace:
    """Level flight along north in still air at sea level: ground speed = TAS, body-x
    specific force = dTAS/dt, alpha = beta = pitch = 0; on ground below 1 m/s."""
    n = t_s.size
    base: dict[str, Any] = {c: np.zeros(n) for c in FLOAT_COLUMNS}
    base.update(
        airspeed_true_m_s=np.abs(tas_m_s),
        air_density_kg_m3=np.full(n, 1.225),
        v_north_m_s=tas_m_s,
        f_x_m_s2=np.gradient(tas_m_s, t_s),
        a_north_m_s2=np.gradient(tas_m_s, t_s),
        f_z_m_s2=np.full(n, -G_M_S2),
    )
    on_ground = np.abs(tas_m_s) < 1.0
    base.update(
        on_ground=on_ground,
        held=np.zeros(n, dtype=bool),
        airborne=~on_ground,
        armed=np.ones(n, dtype=bool),
        contact_load_n=np.zeros((n, 0)),
    )
    base.update(cols)
    return Trace(t_s=t_s, meta=meta or {}, **base)


def rest_trace(duration_s: float = 300.0, rate_hz: float = 100.0, **kw: Any) -> Trace:
    """At rest (TAS 0) for ``duration_s``."""
    t = np.arange(round(duration_s * rate_hz) + 1) / rate_hz
    return synthetic_trace(t, np.zeros(t.size), **kw)


def constant_trace(v_m_s: float, duration_s: float = 120.0, rate_hz: float = 100.0) -> Trace:
    """Steady flight at ``v_m_s``."""
    t = np.arange(round(duration_s * rate_hz) + 1) / rate_hz
    return synthetic_trace(t, np.full(t.size, v_m_s))


def throw_trace(
    t_throw_s: float = 10.0,
    stroke_s: float = 0.4,
    v_end_m_s: float = 15.0,
    duration_s: float = 20.0,
    rate_hz: float = 200.0,
) -> Trace:
    """At rest, then a smooth (raised-cosine acceleration) throw 0 -> v_end in stroke_s."""
    t = np.arange(round(duration_s * rate_hz) + 1) / rate_hz
    s = np.clip((t - t_throw_s) / stroke_s, 0.0, 1.0)
    v = v_end_m_s * (s - np.sin(2 * np.pi * s) / (2 * np.pi))
    return synthetic_trace(t, v)


def test_synthetic_trace_is_consistent() -> None:
    tr = throw_trace()
    assert tr.n == 4001
    assert tr.airspeed_true_m_s[-1] == 15.0
    assert np.isclose(np.trapezoid(tr.f_x_m_s2, tr.t_s), 15.0, atol=1e-6)
