"""flight.png: one simulated flight at a glance (height, speeds, acceleration, truth, events).

matplotlib (the ``plot`` extra) comes from :func:`fwland.io.plotting.pyplot` when a figure is
drawn, so importing this module costs nothing and needs no display.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from fwland.core.trace import Trace
from fwland.io.plotting import pyplot

_EVENT_STYLE = {
    "t_throw_s": ("tab:purple", "throw"),
    "t_release_s": ("tab:red", "release"),
    "t_touchdown_s": ("tab:orange", "touchdown"),
    "t_rest_s": ("tab:green", "rest"),
}


#: A runway takeoff records its takeoff start and lift-off in the throw / release events.
_RUNWAY_TEXT = {"t_throw_s": "takeoff start", "t_release_s": "lift-off"}


def _events(ax: Any, trace: Trace, label: bool) -> None:
    runway = trace.key.scenario == "runway_takeoff"
    for name, (color, text) in _EVENT_STYLE.items():
        if runway:
            text = _RUNWAY_TEXT.get(name, text)
        t = getattr(trace, name)
        if math.isfinite(t):
            ax.axvline(t, color=color, ls="--", lw=1.0, label=text if label else None)


def plot_flight(
    trace: Trace,
    path: str | Path,
    title: str | None = None,
    airspeed: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> Path:
    """Write a five-panel PNG of ``trace`` to ``path`` and return the path.

    ``airspeed`` adds estimated airspeeds to the speed panel: label -> (t_s, tas_m_s), drawn
    as held steps (e.g. the measured and the Kalman-filtered airspeed,
    :mod:`fwland.sensing.cycles`).
    """
    plt = pyplot("flight.png", " (or pass --no-plot)")
    t = trace.t_s
    fig, axes = plt.subplots(5, 1, figsize=(10, 11), sharex=True, constrained_layout=True)
    ax = axes[0]
    ax.plot(t, trace.height_agl_m, label="CG height AGL")
    ax.plot(t, trace.lowest_contact_agl_m, lw=0.8, label="lowest contact AGL")
    ax.set_ylabel("height (m)")
    ax = axes[1]
    ax.plot(t, trace.airspeed_true_m_s, label="true airspeed")
    ax.plot(t, trace.pitot_flow_m_s, lw=0.6, label="flow at the pitot (true)")
    for label, (t_est, v_est) in (airspeed or {}).items():
        ax.step(t_est, v_est, where="post", lw=0.8, label=label)
    ax.plot(t, trace.groundspeed_m_s, label="groundspeed")
    ax.plot(t, trace.v_down_m_s, lw=0.8, label="v down")
    ax.set_ylabel("speed (m/s)")
    ax = axes[2]
    ax.plot(t, np.hypot(trace.a_north_m_s2, trace.a_east_m_s2), lw=0.8, label="horizontal accel")
    f_norm = np.sqrt(trace.f_x_m_s2**2 + trace.f_y_m_s2**2 + trace.f_z_m_s2**2)
    ax.plot(t, f_norm, lw=0.8, label="|specific force| (IMU)")
    ax.set_ylabel("accel (m/s^2)")
    ax = axes[3]
    ax.plot(t, np.degrees(trace.pitch_rad), label="pitch")
    ax.plot(t, np.degrees(trace.roll_rad), label="roll")
    ax.plot(t, np.degrees(trace.alpha_rad).clip(-30, 30), lw=0.8, label="alpha (clipped)")
    ax2 = ax.twinx()
    ax2.plot(t, trace.throttle_cmd, color="k", lw=0.8, label="throttle")
    ax2.set_ylim(-0.05, 1.05)
    ax2.set_ylabel("throttle")
    ax.set_ylabel("angle (deg)")
    ax = axes[4]
    ax.step(t, trace.on_ground + 0.0, where="post", label="on_ground")
    ax.step(t, trace.held * 0.9, where="post", label="held")
    ax.step(t, trace.airborne * 0.8, where="post", label="airborne")
    if trace.runway_clamp.any():
        ax.step(t, trace.runway_clamp * 0.7, where="post", label="runway clamp")
    ax.set_ylabel("truth")
    ax.set_xlabel("time (s)")
    for i, ax in enumerate(axes):
        _events(ax, trace, label=i == 0)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=7)
    fig.suptitle(title or _title(trace))
    out = Path(path)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def _title(trace: Trace) -> str:
    k = trace.key
    extra = " (failed launch)" if trace.failed_launch else ""
    return f"{k.airframe} / {k.scenario}  seed {k.seed}  draw {k.draw_index}{extra}"
