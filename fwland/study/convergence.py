"""The physics-rate convergence study (docs/world.md "Integration"): the same draws flown at
several JSBSim rates and compared, run by run, with a fine reference rate.

Each flight of a draw at a rate gives its measured facts (:func:`flight_facts`: touchdown time,
slide distance, release airspeed, touchdown sink, lift-off, rest, bounces after the touchdown)
and the sweep's metrics at every grid point on both airspeed paths (the sensors' random streams
are keyed per trace sample, so at one trace rate every rate sees the same noise: a difference
is the integration's). :func:`compare` reduces a rate's runs against the reference's to the
figures :class:`Tolerances` bounds; :func:`passes` says whether a rate is converged.
``scripts/study_convergence.py`` runs the whole study and draws its figure;
``tests/integration/test_convergence.py`` keeps the tolerances on a few draws at the chosen
rate.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

from fwland.core import seeding
from fwland.core.trace import Trace
from fwland.sim.errors import SimulationError
from fwland.sim.scenarios import draw_scenario
from fwland.sim.simulator import DEFAULT_PHYSICS, PhysicsRates, simulate
from fwland.sim.world import JSBSIM_TURBULENCE_FLOOR_M
from fwland.study.aggregate import Aggregator, order_statistic
from fwland.study.plan import SimTask, SweepPlan
from fwland.study.recommend import recommend
from fwland.study.worker import _points, evaluate_trace_paths

#: The reference: twice the rate the simulator used before issue 14 (600 Hz).
REFERENCE_PHYSICS_HZ = 1200.0
#: The trace rate of the study: the sweep's (:func:`fwland.sim.simulator.simulate`'s default).
STUDY_TRACE_HZ = 200.0
#: The rates of the study: whole multiples of the trace rate (JSBSim takes a whole number of
#: steps per trace sample, so 300 Hz would be flown as 400 Hz).
STUDY_RATES_HZ: tuple[float, ...] = (1200.0, 800.0, 600.0, 400.0, 200.0)
#: Per-phase rates of the study (contact / air / rest, fwland.sim.simulator.PhysicsRates): the
#: sweep's default and the air rate alone.
STUDY_PHASE_RATES: tuple[PhysicsRates, ...] = (
    DEFAULT_PHYSICS,
    PhysicsRates(DEFAULT_PHYSICS.contact_hz, DEFAULT_PHYSICS.air_hz, DEFAULT_PHYSICS.contact_hz),
)

#: Facts of one flight compared with the reference (nan where the flight has none).
FACTS: tuple[str, ...] = (
    "t_touchdown_s",
    "slide_distance_m",
    "release_airspeed_m_s",
    "release_groundspeed_m_s",
    "touchdown_sink_m_s",
    "liftoff_s",
    "t_rest_s",
    "bounces",
    "rocking_p95_rad_s",
    "parked_f_z_sd_m_s2",
    "contact_toggles",
    "jsbsim_turbulence",
)
#: Delay metrics compared per run (their median and p95 absolute difference).
DELAYS: tuple[str, ...] = ("landing_delay_s", "takeoff_delay_s")
#: Event metrics that must be identical per run.
EVENTS: tuple[str, ...] = (
    "missed_landing",
    "false_landed_count",
    "false_disarm",
    "false_flying_count",
    "missed_takeoff",
    "premature_takeoff",
    "disarm_in_hand",
)


@dataclass(frozen=True)
class Tolerances:
    """How close a rate must stay to the reference (docs/world.md explains each number).

    ``facts``: name -> (absolute, relative) bound; a run is within when its difference is at
    most the larger of the two. The ``share`` of runs must be within (the rest are counted, not
    hidden: a bounce or a gust one rate meets and the other misses). Delays: the median and p95
    over runs of the absolute difference. Events: the share of runs whose every event count is
    identical, at the PX4 default and at the recommended settings, on both airspeed paths.
    """

    facts: tuple[tuple[str, float, float], ...] = (
        ("t_touchdown_s", 0.05, 0.0),
        ("liftoff_s", 0.05, 0.0),
        ("slide_distance_m", 0.05, 0.05),
        ("release_airspeed_m_s", 0.0, 0.02),
        ("release_groundspeed_m_s", 0.0, 0.02),
        ("touchdown_sink_m_s", 0.05, 0.0),
        ("rocking_p95_rad_s", 0.002, 0.10),
        ("parked_f_z_sd_m_s2", 0.005, 0.10),
    )
    share: float = 0.95
    delay_median_s: float = 0.05
    delay_p95_s: float = 0.1
    events_share: float = 0.99


DEFAULT_TOLERANCES = Tolerances()
#: Turbulent flights are compared with the reference flown with another JSBSim seed: a rate
#: passes there when no share is lower than that yardstick's by more than this ...
YARDSTICK_SHARE_MARGIN = 0.10
#: ... and no p95 difference larger than this factor times the yardstick's (or the tolerance).
YARDSTICK_P95_FACTOR = 1.5


def jsbsim_turbulence_acts(trace: Trace) -> bool:
    """Whether JSBSim's own (per-step random) turbulence acted on the flight: turbulence on,
    some wind, and the flight above 10 ft, where it starts (docs/world.md)."""
    w = trace.meta["draw"]
    return (
        bool(w.get("turbulence_on"))
        and float(w.get("wind_u10_m_s", 0.0)) > 0.0
        and float(np.max(trace.height_agl_m)) > JSBSIM_TURBULENCE_FLOOR_M
    )


def flight_facts(trace: Trace) -> dict[str, float]:
    """The :data:`FACTS` of one flight: ``bounces`` (airborne stretches after the touchdown),
    ``parked_f_z_sd_m_s2`` (the standard deviation of the specific force along body z while
    parked after rest: contact chatter shows there), ``contact_toggles`` (contacts making or
    losing contact after the touchdown, or in the whole run when it starts on the ground)."""
    meta = trace.meta
    bounces = math.nan
    start = 0.0
    if math.isfinite(trace.t_touchdown_s):
        after = trace.t_s >= trace.t_touchdown_s
        air = (trace.airborne & after).astype(np.int8)
        bounces = float(np.count_nonzero(np.diff(air) == 1))
        start = trace.t_touchdown_s
    parked = trace.on_ground & ~trace.held & (trace.t_s >= trace.t_rest_s)
    if math.isfinite(trace.t_throw_s):
        parked &= trace.t_s < trace.t_throw_s
    f_z_sd = float(np.std(trace.f_z_m_s2[parked])) if parked.sum() > 10 else math.nan
    loaded = (trace.contact_load_n[trace.t_s >= start] > 0.0).astype(np.int8)
    toggles = float(np.count_nonzero(np.diff(loaded, axis=0))) if loaded.shape[0] > 1 else 0.0
    if not trace.on_ground.any():
        toggles = math.nan
    return {
        "t_touchdown_s": trace.t_touchdown_s,
        "slide_distance_m": float(meta.get("slide_distance_m", math.nan)),
        "release_airspeed_m_s": float(meta.get("release_airspeed_m_s", math.nan)),
        "release_groundspeed_m_s": float(meta.get("release_groundspeed_m_s", math.nan)),
        "touchdown_sink_m_s": float(meta.get("touchdown_sink_m_s", math.nan)),
        "liftoff_s": float(meta.get("liftoff_s", math.nan)),
        "t_rest_s": trace.t_rest_s,
        "bounces": bounces,
        "rocking_p95_rad_s": float(meta.get("rocking_p95_rad_s", math.nan)),
        "parked_f_z_sd_m_s2": f_z_sd,
        "contact_toggles": toggles,
        "jsbsim_turbulence": float(jsbsim_turbulence_acts(trace)),
    }


def fly_at(
    task: SimTask, physics_hz: float | PhysicsRates, rate_hz: float, *, reseed: bool = False
) -> dict[str, Any]:
    """One draw of ``task`` at ``physics_hz`` (one rate, or one per phase; trace at
    ``rate_hz``): its facts and, per
    airspeed path, its :class:`~fwland.metrics.definitions.RunMetrics` at every point.
    ``reseed``: JSBSim's random numbers (its turbulence) from another seed, nothing else."""
    run = task.run
    base, points = _points(task.profile, task.base_values, task.grid_names, task.point_values)
    draw = draw_scenario(run.airframe, run.scenario, run.seed, run.draw_index)
    props = {}
    if reseed:
        key = (run.seed, run.airframe, run.scenario, run.draw_index, "jsbsim-reseeded")
        props["simulation/randomseed"] = float(seeding.int_seed(*key))
    try:
        trace = simulate(draw, rate_hz=rate_hz, physics_hz=physics_hz, model_properties=props)
    except SimulationError as exc:
        return {"status": f"{type(exc).__name__}: {exc}", "facts": {}, "metrics": {}}
    metrics = evaluate_trace_paths(
        trace,
        points,
        sensor=task.sensor,
        airspeed_paths=task.airspeed_paths,
        profile=task.profile,
        seed=run.seed,
        base=base,
    )
    return {"status": "ok", "facts": flight_facts(trace), "metrics": metrics}


def recommended_index(
    plan: SweepPlan, airframe: str, path: str, runs: Sequence[tuple[str, Mapping[str, Any]]]
) -> int:
    """The point the sweep's rule (:mod:`fwland.study.recommend`) recommends from ``runs``
    (``(scenario, fly_at result)`` of one airframe), as the reports choose it."""
    aggs = {sc: Aggregator(len(plan.points)) for sc in plan.scenarios[airframe]}
    for sc, r in runs:
        if r["status"] == "ok":
            aggs[sc].add(r["metrics"][path])
    n = plan.n_grid
    tables = {sc: a.table() for sc, a in aggs.items()}
    every = Aggregator.combined(list(aggs.values())).table()
    delay = tables.get("approach", every)
    rec = recommend(
        {k: np.asarray(v)[:n] for k, v in every.items()},
        np.asarray(plan.point_values[:n]),
        plan.default_values,
        delay_table={k: np.asarray(v)[:n] for k, v in delay.items()},
    )
    return rec.index


def _quantile(x: Sequence[float], q: float) -> float:
    a = np.asarray(x, dtype=np.float64)
    return float(np.quantile(a, q)) if a.size else math.nan


def _share(ok: Sequence[bool]) -> float:
    return float(np.mean(ok)) if len(ok) else math.nan


def compare(
    ref: Sequence[Mapping[str, Any]],
    runs: Sequence[Mapping[str, Any]],
    points: Mapping[str, Sequence[Mapping[str, int]]],
    subset: Sequence[int] | None = None,
    tol: Tolerances = DEFAULT_TOLERANCES,
) -> dict[str, float]:
    """One rate's runs against the reference's (same draws, same order), over the runs
    ``subset`` (indices; None: all).

    ``points``: label -> per run, the point index per airspeed path (e.g. ``{"default": [...],
    "recommended": [...]}``; the recommendation depends on the airframe and the path).
    Returns: ``runs``, ``failed`` (flights that failed at this rate but not at the reference,
    or the other way round), per fact of :attr:`Tolerances.facts` the share of runs within its
    bound (``<fact>_within``; a fact one flight has and the other has not is outside) and the
    p95 and largest difference, ``bounces_same`` and ``contact_toggles_same``, per delay and
    point label the median and p95 absolute difference, and per point label the share of runs
    (times paths) whose events are all identical (a delay one flight has and the other has not
    counts as different).
    """
    index = range(len(runs)) if subset is None else subset
    out: dict[str, float] = {"runs": float(len(index))}
    out["failed"] = float(
        sum((ref[i]["status"] == "ok") != (runs[i]["status"] == "ok") for i in index)
    )
    ok = [i for i in index if ref[i]["status"] == runs[i]["status"] == "ok"]

    def fact_pairs(name: str) -> list[tuple[float, float]]:
        pairs = [(float(ref[i]["facts"][name]), float(runs[i]["facts"][name])) for i in ok]
        return [(r, x) for r, x in pairs if math.isfinite(r) or math.isfinite(x)]

    for name, abs_tol, rel_tol in tol.facts:
        fp = fact_pairs(name)
        out[f"{name}_within"] = _share(
            [abs(x - r) <= max(abs_tol, rel_tol * abs(r)) for r, x in fp]  # nan: outside
        )
        diffs = [abs(x - r) for r, x in fp if math.isfinite(x) and math.isfinite(r)]
        out[f"{name}_p95_diff"] = _quantile(diffs, 0.95)
        out[f"{name}_max_diff"] = max(diffs) if diffs else math.nan
    for name in ("bounces", "contact_toggles"):
        out[f"{name}_same"] = _share([r == x for r, x in fact_pairs(name)])
    for label, at in points.items():
        same: list[bool] = []
        diffs_by: dict[str, list[float]] = {d: [] for d in DELAYS}
        for i in ok:
            for path, ma in ref[i]["metrics"].items():
                mb, k = runs[i]["metrics"][path], at[i][path]
                equal = all(getattr(ma, e)[k] == getattr(mb, e)[k] for e in EVENTS)
                for d in DELAYS:
                    x, y = float(getattr(ma, d)[k]), float(getattr(mb, d)[k])
                    if math.isfinite(x) and math.isfinite(y):
                        diffs_by[d].append(abs(y - x))
                    elif math.isfinite(x) != math.isfinite(y):
                        equal = False  # detected at one rate only
                same.append(equal)
        out[f"events_same_{label}"] = _share(same)
        for d, diffs in diffs_by.items():
            out[f"{d}_median_diff_{label}"] = _quantile(diffs, 0.5)
            out[f"{d}_p95_diff_{label}"] = _quantile(diffs, 0.95)
    return out


def passes(figures: Mapping[str, float], tol: Tolerances = DEFAULT_TOLERANCES) -> list[str]:
    """What a rate's :func:`compare` figures fail against the tolerances (empty: none)."""
    fails = []
    if figures["failed"] > 0:
        fails.append(f"{int(figures['failed'])} flights failed at one rate only")
    for name, _abs, _rel in tol.facts:
        share = figures[f"{name}_within"]
        if math.isfinite(share) and share < tol.share:
            fails.append(f"{name}: {100 * share:.1f} % of runs within")
    for key, value in figures.items():
        if key.startswith("events_same_") and value < tol.events_share:
            fails.append(f"{key}: {100 * value:.1f} % of runs")
        delay = any(key.startswith(d) for d in DELAYS)
        if delay and "_median_diff_" in key and value > tol.delay_median_s:
            fails.append(f"{key}: {value:.3f} s")
        if delay and "_p95_diff_" in key and value > tol.delay_p95_s:
            fails.append(f"{key}: {value:.3f} s")
    return fails


def worse_than_yardstick(
    figures: Mapping[str, float],
    yardstick: Mapping[str, float],
    tol: Tolerances = DEFAULT_TOLERANCES,
) -> list[str]:
    """What a rate's figures over the turbulent flights fail against the yardstick's (the
    reference flown with another JSBSim seed: the differences any new turbulence realisation
    makes): a share lower by more than :data:`YARDSTICK_SHARE_MARGIN`, a p95 difference above
    :data:`YARDSTICK_P95_FACTOR` times the yardstick's and above the tolerance."""
    fails = []
    if figures["failed"] > 0:
        fails.append(f"{int(figures['failed'])} flights failed at one rate only")
    for key, value in figures.items():
        y = yardstick.get(key, math.nan)
        if not (math.isfinite(value) and math.isfinite(y)):
            continue
        if (key.endswith("_within") or "_same" in key) and value < y - YARDSTICK_SHARE_MARGIN:
            fails.append(f"{key}: {100 * value:.1f} % (another seed: {100 * y:.1f} %)")
        delay = any(key.startswith(d) for d in DELAYS)
        if delay and "_p95_diff" in key and value > max(YARDSTICK_P95_FACTOR * y, tol.delay_p95_s):
            fails.append(f"{key}: {value:.3f} s (another seed: {y:.3f} s)")
    return fails


def distribution_figures(
    ref: Sequence[Mapping[str, Any]],
    runs: Sequence[Mapping[str, Any]],
    points: Mapping[str, Sequence[Mapping[str, int]]],
    subset: Sequence[int] | None = None,
) -> dict[str, float]:
    """The same runs compared as samples, not run by run (for a change that draws new random
    numbers, such as the trace rate): per fact the two-sample Kolmogorov-Smirnov p-value
    (``<fact>_ks_p``), per delay and point label the median and p95 over runs at both
    configurations (``<delay>_median_<label>`` and ``_ref``, missed detections as inf), and per
    point label the events summed over runs and paths (``events_<label>`` and ``_ref``)."""
    index = range(len(runs)) if subset is None else subset
    ok_ref = [ref[i] for i in index if ref[i]["status"] == "ok"]
    ok = [runs[i] for i in index if runs[i]["status"] == "ok"]
    out: dict[str, float] = {}
    for name in FACTS:
        a = [float(r["facts"][name]) for r in ok_ref if math.isfinite(r["facts"][name])]
        b = [float(r["facts"][name]) for r in ok if math.isfinite(r["facts"][name])]
        out[f"{name}_ks_p"] = float(stats.ks_2samp(a, b).pvalue) if a and b else math.nan
    for label, at in points.items():
        for tag, sample in (("", ok), ("_ref", ok_ref)):
            idx = [i for i in index if (runs if not tag else ref)[i]["status"] == "ok"]
            events = 0.0
            delays: dict[str, list[float]] = {d: [] for d in DELAYS}
            for i, r in zip(idx, sample, strict=True):
                for path, m in r["metrics"].items():
                    k = at[i][path]
                    events += sum(float(getattr(m, e)[k]) for e in EVENTS)
                    for d, member in (
                        ("landing_delay_s", m.has_touchdown),
                        ("takeoff_delay_s", m.has_launch),
                    ):
                        v = float(getattr(m, d)[k])
                        if member:
                            delays[d].append(math.inf if math.isnan(v) else v)
            out[f"events_{label}{tag}"] = events
            for d, values in delays.items():
                col = np.asarray(values, dtype=np.float64).reshape(-1, 1)
                out[f"{d}_median_{label}{tag}"] = float(order_statistic(col, 0.5)[0])
                out[f"{d}_p95_{label}{tag}"] = float(order_statistic(col, 0.95)[0])
    return out
