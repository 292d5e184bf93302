"""The recommendation rule (SPEC 8): the safest grid point of an airframe, and why."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

#: The recommendation rule, stated in every report (SPEC 8).
RECOMMENDATION_RULE = (
    "safest setting: among grid points with zero observed false disarms in the air, zero "
    "premature takeoffs in hand and zero disarms in hand over all runs of the airframe, the "
    "lowest p95 landing delay from touchdown over the approach runs (a missed landing counts "
    "as infinite); ties go to the lower missed-landing rate (all runs with a landing), then the "
    "lower false-landed rate, then the lower p95 takeoff delay, then the point closest to the "
    "PX4 default (range-normalised), then grid order"
)
#: Used instead when no grid point qualifies.
FALLBACK_RULE = (
    "no grid point had zero false disarms, premature takeoffs and disarms in hand (events no "
    "setting of the swept parameters prevents); chose the fewest such events, then the "
    "lowest p95 landing delay over the approach runs, then the same tie-breaks"
)


@dataclass(frozen=True)
class Recommendation:
    """The chosen grid point (index into the point list) and the rule that chose it."""

    index: int
    rule: str
    qualified: bool
    n_qualified: int


def recommend(
    table: Mapping[str, npt.ArrayLike],
    point_values: npt.ArrayLike,
    default_values: Sequence[float] | None = None,
    delay_table: Mapping[str, npt.ArrayLike] | None = None,
) -> Recommendation:
    """Pick the safest point from an aggregate table (scenario "all" of one airframe).

    ``delay_table`` (default ``table``): where the p95 landing delay comes from (the approach
    scenario's table). ``point_values``: ``(P, k)`` values of the swept parameters;
    ``default_values``: ``(k,)`` PX4 defaults (for the distance tie-break). Deterministic: a
    total order ending in the index.
    """
    col = {k: np.asarray(v, dtype=np.float64) for k, v in table.items()}
    delay_src = delay_table if delay_table is not None else table
    p95_all = np.asarray(delay_src["landing_delay_p95_s"], dtype=np.float64)
    pts = np.asarray(point_values, dtype=np.float64).reshape(len(col["runs_n"]), -1)
    bad = col["false_disarm_n"] + col["premature_takeoff_n"] + col["disarm_in_hand_n"]
    qualified = bad == 0
    if default_values is None or pts.shape[1] == 0:
        dist = np.zeros(len(pts))
    else:
        span = np.ptp(pts, axis=0)
        span = np.where(span > 0, span, 1.0)
        dist = np.abs((pts - np.asarray(default_values, dtype=np.float64)) / span).sum(axis=1)

    def key(i: int) -> tuple[float, ...]:
        return (
            float(bad[i]) if not qualified.any() else 0.0,
            _nan_last(p95_all[i]),
            _nan_last(col["missed_landing_rate"][i]),
            _nan_last(col["false_landed_rate"][i]),
            _nan_last(col["takeoff_delay_p95_s"][i]),
            float(np.round(dist[i], 9)),
            float(i),
        )

    candidates = [i for i in range(len(pts)) if qualified[i]] or list(range(len(pts)))
    best = min(candidates, key=key)
    rule = RECOMMENDATION_RULE if qualified.any() else FALLBACK_RULE
    return Recommendation(best, rule, bool(qualified.any()), int(qualified.sum()))


def _nan_last(x: float) -> float:
    return math.inf if math.isnan(x) else float(x)
