"""A real log as a run of a sweep: what PX4 decided in the flight stands in for the truth, so that
the sweep's own metrics (:func:`fwland.metrics.fast.run_metrics`, docs/metrics.md) measure a
replay's parameter points against it, and the sweep's aggregates, recommendation rule and heat
maps apply unchanged (:mod:`fwland.study.corpus_report`).

A log has no ground truth, only PX4's logged landed state, itself a detection. The mapping
(docs/replay.md, "Many logs at once"), with ``tol`` the replay's match tolerance (0.3 s):

- before the first logged takeoff (a log that starts landed), the vehicle is ``held``: the log
  cannot tell a hand from the ground, and this is the phase in which a sweep's launch metrics
  look for a premature takeoff or a disarm; the release is the logged takeoff, the throw
  ``tol`` before it. So ``takeoff_delay_s`` is the reconstructed takeoff minus the logged one
  (down to ``-tol``), ``premature_takeoff`` a reconstructed takeoff more than ``tol`` before it,
  ``disarm_in_hand`` an auto-disarm before it;
- while the log says flying the vehicle is ``airborne``, except the last ``tol`` before each
  logged landing (a reconstructed landing that much early is the same landing, not a false
  one); ``false_landed`` and ``false_disarm`` are counted there;
- the touchdown is the first logged landing after the takeoff, less ``tol``; from then on, while
  the log says landed, the vehicle is ``on_ground`` (parked: ``false_flying``), except the last
  ``tol`` before a later logged takeoff. ``landing_delay_s`` and ``disarm_delay_s`` are given
  against the logged landing itself (the ``tol`` is added back, so they can be down to
  ``-tol``); ``missed_landing`` is no reconstructed landing within 10 s of it (or flying at the
  end while the log is landed).

Cycles where the log says nothing (before its first landed sample) are neither. The delays use
the first logged takeoff and the first logged landing after it; later flights in the same log
count for the false landings and disarms only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core.arrays import FloatArray
from fwland.logs.topics import LogReference
from fwland.metrics.definitions import RunMetrics
from fwland.metrics.fast import run_metrics
from fwland.metrics.truth import Truth


@dataclass(frozen=True)
class LogTruth:
    """The truth of one log on its cycle clock (:func:`log_truth`) and the shift its delays get."""

    truth: Truth
    t_takeoff_s: float  # the first logged takeoff (nan: none)
    t_landing_s: float  # the first logged landing after it (nan: none)
    tolerance_s: float


def _windows(t: FloatArray, times: Sequence[float], width_s: float) -> Any:
    """Cycles within ``width_s`` before any of ``times`` (``[x - width, x)``)."""
    out = np.zeros(t.shape, dtype=bool)
    for x in times:
        out |= (t >= x - width_s) & (t < x)
    return out


def log_truth(
    t_s: npt.ArrayLike, logged: npt.ArrayLike, ref: LogReference, tolerance_s: float
) -> LogTruth:
    """The log's truth (module docstring): ``t_s`` the cycle times, ``logged`` the logged landed
    state held at them (1.0 / 0.0, nan where unknown), ``ref`` the logged transitions."""
    t = np.asarray(t_s, dtype=np.float64)
    lg = np.asarray(logged, dtype=np.float64)
    known = np.isfinite(lg)
    flying, landed = known & (lg == 0.0), known & (lg == 1.0)
    t0 = float(t[0]) if t.size else math.nan
    trs = [tr for tr in ref.transitions if tr.t_s >= t0]
    takeoffs = [tr.t_s for tr in trs if not tr.landed]
    landings = [tr.t_s for tr in trs if tr.landed]
    starts_landed = bool(landed[0]) if t.size else False
    t_takeoff = takeoffs[0] if takeoffs and starts_landed else math.nan
    after = [x for x in landings if not x < t_takeoff] if math.isfinite(t_takeoff) else landings
    t_landing = after[0] if after else math.nan
    held = landed & (t < t_takeoff) if math.isfinite(t_takeoff) else np.zeros(t.shape, bool)
    near_landing = _windows(t, landings, tolerance_s)
    near_takeoff = _windows(t, [x for x in takeoffs if x != t_takeoff], tolerance_s)
    truth = Truth(
        t_s=t,
        on_ground=(landed & ~held & ~near_takeoff) | (near_landing & known),
        held=held,
        airborne=flying & ~near_landing,
        t_touchdown_s=t_landing - tolerance_s,
        t_rest_s=t_landing - tolerance_s,
        t_throw_s=t_takeoff - tolerance_s,
        t_release_s=t_takeoff,
    )
    return LogTruth(truth, t_takeoff, t_landing, tolerance_s)


@dataclass(frozen=True)
class _Grid:
    """The two ``(n, P)`` arrays the metrics read (a detector's GridOutput on the log's clock)."""

    t_s: Any
    landed: Any
    disarm: Any


def log_run_metrics(
    lt: LogTruth, landed: npt.ArrayLike, disarm: npt.ArrayLike, disarm_land_s: npt.ArrayLike
) -> RunMetrics:
    """The sweep's metrics of one log at ``P`` points: ``landed`` / ``disarm`` ``(n, P)`` on the
    truth's clock, ``disarm_land_s`` COM_DISARM_LAND per point; landing and disarm delays
    relative to the logged landing (module docstring)."""
    grid = _Grid(lt.truth.t_s, np.asarray(landed, bool), np.asarray(disarm, bool))
    m = run_metrics(lt.truth, grid, np.asarray(disarm_land_s, dtype=np.float64))
    shift = lt.tolerance_s
    return replace(
        m,
        landing_delay_s=m.landing_delay_s - shift,
        landing_delay_rest_s=m.landing_delay_rest_s - shift,
        disarm_delay_s=m.disarm_delay_s - shift,
    )
