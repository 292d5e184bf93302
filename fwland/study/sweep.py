"""The sweep (issue 5, DESIGN tiers): Monte Carlo flights x sensor paths x detector grid.

Tiers, each reusing what is upstream of it:

1. **Simulation points** (airframe, scenario, draw): one JSBSim run each
   (:func:`fwland.sim.simulator.simulate`), spread over an executor (:mod:`fwland.study.executors`:
   local processes by default, or dask). Draw values and every random stream are keyed by
   (seed, airframe, scenario, draw, stream) through :mod:`fwland.core.seeding`, so results do not
   depend on worker count or order.
2. **Sensor / estimation** per airspeed path (``kalman`` / ``px4``): the trace is reused.
3. **Detector grid**: the whole grid (plus the PX4 default point when it is not on the grid) is
   evaluated at once per input table (:func:`fwland.detector.grid.run_grid`), then
   :func:`fwland.metrics.per_run.run_metrics`. A worker returns only these compact per-point
   metrics.

Finished runs are appended to the run store (:mod:`fwland.study.runstore`) as they complete (safe
against a killed process; ``resume=True`` continues). The reports are then streamed from the
store in a fixed order (airframe, scenario, draw) by :func:`fwland.study.report.write_reports`: rows
go straight to disk, only the per-point delay arrays needed for quantiles are held; files are
written atomically, the ``<airframe>.json`` completion marker last. A failed run (exception,
timeout, dead worker) is a row with its reason, counted in the summary; the sweep goes on.

Library use: the local process pool starts workers with ``spawn``, so a script calling
:func:`run_sweep` needs the usual ``if __name__ == "__main__":`` guard.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fwland.core.errors import FwlandError
from fwland.metrics.per_run import (
    BOOL_METRICS,
    COUNT_METRICS,
    POINT_METRICS,
    RUN_FLAGS,
    RunMetrics,
    run_metrics,
    truth_at,
)

#: Scenario families run when none are given (each airframe runs those it supports).
DEFAULT_SCENARIOS: tuple[str, ...] = ("approach", "hand_launch", "loiter", "ground_wind")
#: Monte Carlo draws per airframe and scenario of the default study.
DEFAULT_RUNS = 40
#: Default grid axes: name -> (lowest, highest, step), clipped to the profile's range.
DEFAULT_GRID_SPEC: tuple[tuple[str, float, float, float], ...] = (
    ("LNDFW_AIRSPD_MAX", 2.0, 20.0, 1.0),  # defaults 6 (px4-1.18) and 8 (px4-1.8); 20: windy
    ("LNDFW_VELI_MAX", 2.0, 14.0, 1.0),  # default 8 in both profiles
)
AIRSPEED_PATH_CHOICES: tuple[str, ...] = ("kalman", "px4", "both")
#: Wall-clock limit of one simulation point (s); longer is recorded as a timeout failure.
DEFAULT_TASK_TIMEOUT_S = 600.0


@dataclass(frozen=True)
class SweepConfig:
    """Everything a sweep needs, as the CLI takes it (validated by :func:`plan_sweep`).

    ``grid`` / ``set_values``: ``NAME=START:STOP:STEP`` / ``NAME=V1,V2`` and ``NAME=VALUE``
    strings (PX4 names and units); empty ``airframes`` / ``scenarios`` / ``grid`` mean the
    defaults. ``jobs`` None: all cores. ``command_line`` is recorded in the JSON sidecar.
    """

    airframes: tuple[str, ...] = ()
    scenarios: tuple[str, ...] = ()
    runs: int = DEFAULT_RUNS
    grid: tuple[str, ...] = ()
    set_values: tuple[str, ...] = ()
    params_file: str | None = None
    profile: str = "px4-1.18"
    airspeed_path: str = "kalman"
    sensor: str = "ms4525"
    seed: int = 0
    jobs: int | None = None
    output_dir: str = "reports"
    executor: str = "process"
    scheduler: str | None = None
    resume: bool = False
    task_timeout_s: float | None = DEFAULT_TASK_TIMEOUT_S
    command_line: str = ""


@dataclass(frozen=True)
class SimTask:
    """One simulation point and what its worker needs, as plain picklable data.

    The worker re-derives the scenario draw (seeded, deterministic) and rebuilds the parameter
    sets from ``base_values`` + ``grid_names`` / ``point_values`` (cached per process).
    """

    airframe: str
    scenario: str
    draw_index: int
    seed: int
    profile: str
    sensor: Any  # fwland.sensing.sensors.SensorConfig (a plain frozen dataclass)
    airspeed_paths: tuple[str, ...]
    base_values: tuple[tuple[str, float], ...]
    grid_names: tuple[str, ...]
    point_values: tuple[tuple[float, ...], ...]

    @property
    def key(self) -> str:
        return task_key(self.airframe, self.scenario, self.draw_index)


def task_key(airframe: str, scenario: str, draw_index: int) -> str:
    """Run-store key of a simulation point."""
    return f"{airframe}/{scenario}/{draw_index}"


@dataclass(frozen=True)
class SweepPlan:
    """A validated sweep: every input checked before any work (issue 6)."""

    config: SweepConfig
    airframes: tuple[str, ...]
    scenarios: Mapping[str, tuple[str, ...]]  # per airframe, in run order
    grid_names: tuple[str, ...]  # as the user gave them
    grid_axes: tuple[tuple[float, ...], ...]
    base: Any  # ParamSet
    points: tuple[Any, ...]  # grid points, then the PX4 default when off-grid
    point_values: tuple[tuple[float, ...], ...]
    point_kinds: tuple[str, ...]  # "grid" | "px4_default"
    default_index: int
    default_values: tuple[float, ...]
    airspeed_paths: tuple[str, ...]
    sensor: Any  # SensorConfig
    output_dir: Path
    skipped_airframes: tuple[str, ...] = ()  # fly none of the requested scenarios

    @property
    def n_grid(self) -> int:
        return sum(k == "grid" for k in self.point_kinds)

    @property
    def n_tasks(self) -> int:
        return self.config.runs * sum(len(s) for s in self.scenarios.values())

    def settings(self) -> dict[str, Any]:
        """What changes the results (the run store refuses a resume when these differ)."""
        c = self.config
        return {
            "airframes": list(self.airframes),
            "scenarios": {a: list(s) for a, s in self.scenarios.items()},
            "runs": c.runs,
            "grid": {n: list(v) for n, v in zip(self.grid_names, self.grid_axes, strict=True)},
            "base_params": dict(self.base.values),
            "profile": c.profile,
            "airspeed_paths": list(self.airspeed_paths),
            "sensor": c.sensor,
            "seed": c.seed,
        }

    def tasks(self, skip: frozenset[str] = frozenset()) -> Iterator[SimTask]:
        """Simulation tasks in run order (airframe, scenario, draw), lazily."""
        base = tuple(self.base.values.items())
        for af in self.airframes:
            for sc in self.scenarios[af]:
                for i in range(self.config.runs):
                    if task_key(af, sc, i) in skip:
                        continue
                    yield SimTask(
                        af,
                        sc,
                        i,
                        self.config.seed,
                        self.config.profile,
                        self.sensor,
                        self.airspeed_paths,
                        base,
                        self.grid_names,
                        self.point_values,
                    )

    def sort_key(self, key: str) -> tuple[int, int, int]:
        """Order of run-store keys in the reports: airframe, scenario, draw."""
        af, sc, i = key.split("/")
        return (self.airframes.index(af), self.scenarios[af].index(sc), int(i))


@dataclass(frozen=True)
class SweepResult:
    """What a finished sweep wrote and found."""

    output_dir: Path
    files: tuple[Path, ...]
    summaries: tuple[Mapping[str, Any], ...]
    n_runs: int
    n_failed: int
    failures: Mapping[str, int] = field(default_factory=dict)
    notes: tuple[str, ...] = ()


# --------------------------------------------------------------------------------------------
# Validation and planning (no files written, no work started)
# --------------------------------------------------------------------------------------------


def default_grid(profile: str) -> dict[str, tuple[float, ...]]:
    """The default study grid: DEFAULT_GRID_SPEC clipped to the profile's PX4 ranges."""
    from fwland.core.grid import grid_axis
    from fwland.core.params import canonical_name, param_specs

    specs = param_specs(profile)
    out: dict[str, tuple[float, ...]] = {}
    for name, lo, hi, step in DEFAULT_GRID_SPEC:
        spec = specs[canonical_name(name, profile)]
        out[name] = grid_axis(max(lo, float(spec.min)), min(hi, float(spec.max)), step)
    return out


def _check_scenarios(config: SweepConfig, airframes: Sequence[str]) -> dict[str, tuple[str, ...]]:
    from fwland.sim.airframes import get_airframe
    from fwland.sim.scenarios import SCENARIO_NAMES
    from fwland.study.checks import check_choices

    wanted = check_choices(
        config.scenarios or DEFAULT_SCENARIOS,
        SCENARIO_NAMES,
        what="scenario",
        option="--scenario",
        list_command="fwland airframes",
    )
    out = {af: tuple(s for s in wanted if s in get_airframe(af).scenarios) for af in airframes}
    for sc in wanted:
        if not any(sc in s for s in out.values()):
            raise FwlandError(
                f"--scenario {sc}: none of the airframes {', '.join(airframes)} flies it "
                "(see `fwland airframes`)"
            )
    return {af: s for af, s in out.items() if s}


def _check_basics(c: SweepConfig) -> None:
    from fwland.study.checks import check_choice, check_count, check_scheduler_address, check_seed
    from fwland.study.executors import EXECUTOR_KINDS

    check_count(c.runs, option="--runs")
    check_seed(c.seed)
    if c.jobs is not None:
        check_count(c.jobs, option="--jobs")
    check_choice(
        c.airspeed_path, AIRSPEED_PATH_CHOICES, what="airspeed path", option="--airspeed-path"
    )
    check_choice(c.executor, EXECUTOR_KINDS, what="executor", option="--executor")
    if c.scheduler is not None:
        if c.executor != "dask":
            raise FwlandError(f"--scheduler {c.scheduler} needs --executor dask")
        check_scheduler_address(c.scheduler)


def _base_params(c: SweepConfig) -> Any:
    from fwland.core.grid import parse_assignments
    from fwland.core.params import make_params
    from fwland.io.paramsfile import read_params_file

    values: dict[str, float] = {}
    if c.params_file is not None:
        from fwland.study.checks import check_input_file

        check_input_file(c.params_file, option="--params")
        values.update(read_params_file(c.params_file, c.profile).values)
    set_values = parse_assignments(c.set_values, c.profile)
    base = make_params(c.profile, values)
    return base.with_values(set_values) if set_values else base


def plan_sweep(config: SweepConfig) -> SweepPlan:
    """Validate every input and expand the grid; raises :class:`FwlandError` on bad input."""
    from fwland.core.grid import grid_points, grid_values, parse_assignments, parse_grid
    from fwland.core.params import canonical_name, make_params
    from fwland.core.profiles import PROFILES
    from fwland.sensing.sensors import AIRSPEED_SENSORS, SensorConfig
    from fwland.sim.airframes import AIRFRAMES
    from fwland.study.checks import check_choice, check_choices, check_grid, check_output_dir

    _check_basics(config)
    check_choice(
        config.profile,
        tuple(PROFILES),
        what="profile",
        option="--profile",
        list_command="fwland params --help",
    )
    airframes = check_choices(
        config.airframes or tuple(AIRFRAMES),
        tuple(AIRFRAMES),
        what="airframe",
        option="--airframe",
        list_command="fwland airframes",
    )
    scenarios = _check_scenarios(config, airframes)
    skipped = tuple(af for af in airframes if af not in scenarios)
    airframes = tuple(af for af in airframes if af in scenarios)
    check_choice(config.sensor, AIRSPEED_SENSORS, what="airspeed sensor", option="--sensor")
    sensor = SensorConfig(airspeed_sensor=config.sensor)
    base = _base_params(config)
    grid = parse_grid(config.grid, config.profile) if config.grid else default_grid(config.profile)
    check_grid(grid)
    names = tuple(grid)
    axes = tuple(grid[n] for n in names)
    set_canon = {
        canonical_name(k, config.profile)
        for k in parse_assignments(config.set_values, config.profile)
    }
    for name in names:
        if canonical_name(name, config.profile) in set_canon:
            raise FwlandError(f"{name} is both in --grid and in --set; give it once")
    points = list(grid_points(base, grid))
    px4 = make_params(config.profile)
    default_values = tuple(float(px4[n]) for n in names)
    kinds = ["grid"] * len(points)
    values = list(grid_values(grid))
    match = [i for i, v in enumerate(values) if np.allclose(v, default_values, atol=1e-9)]
    if match:
        default_index = match[0]
    else:
        points.append(base.with_values(dict(zip(names, default_values, strict=True))))
        values.append(default_values)
        kinds.append("px4_default")
        default_index = len(points) - 1
    out_dir = check_output_dir(config.output_dir)
    paths = ("kalman", "px4") if config.airspeed_path == "both" else (config.airspeed_path,)
    return SweepPlan(
        config,
        tuple(airframes),
        scenarios,
        names,
        axes,
        base,
        tuple(points),
        tuple(values),
        tuple(kinds),
        default_index,
        default_values,
        paths,
        sensor,
        out_dir,
        skipped,
    )


# --------------------------------------------------------------------------------------------
# The worker: one simulation point -> compact per-point metrics (a JSON-able record)
# --------------------------------------------------------------------------------------------


def metrics_record(m: RunMetrics) -> dict[str, list[float]]:
    """Per-point metric arrays as plain float lists (exact in JSON)."""
    return {name: np.asarray(getattr(m, name), dtype=np.float64).tolist() for name in POINT_METRICS}


def record_metrics(rec: Mapping[str, Any], path: str) -> RunMetrics:
    """Inverse of :func:`metrics_record` for one airspeed path of a run record."""
    arrays = rec["metrics"][path]
    kw: dict[str, Any] = {}
    for name in POINT_METRICS:
        a = np.asarray(arrays[name], dtype=np.float64)
        if name in BOOL_METRICS:
            kw[name] = a.astype(bool)
        elif name in COUNT_METRICS:
            kw[name] = a.astype(np.int64)
        else:
            kw[name] = a
    kw.update({f: bool(rec["flags"][f]) for f in RUN_FLAGS})
    return RunMetrics(**kw)


@functools.lru_cache(maxsize=4)
def _points(
    profile: str,
    base_values: tuple[tuple[str, float], ...],
    names: tuple[str, ...],
    point_values: tuple[tuple[float, ...], ...],
) -> tuple[Any, tuple[Any, ...]]:
    """(base ParamSet, point ParamSets), built once per worker process."""
    from fwland.core.params import make_params

    base = make_params(profile, dict(base_values))
    points = tuple(base.with_values(dict(zip(names, v, strict=True))) for v in point_values)
    return base, points


def evaluate_trace(
    trace: Any,
    points: Sequence[Any],
    *,
    sensor: Any,
    airspeed_path: str,
    profile: str,
    seed: int,
    base: Any = None,
) -> RunMetrics:
    """Tiers 2 and 3 on one simulated trace: sensors/estimation -> detector grid -> metrics.

    ``points``: ParamSets of one profile; returns metrics with arrays ``(len(points),)``.
    """
    from fwland.detector.grid import run_grid
    from fwland.sensing.cycles import build_detector_inputs

    inputs = build_detector_inputs(
        trace,
        sensor=sensor,
        airspeed_path=airspeed_path,
        profile=profile,
        seed=seed,
        params=base if base is not None else points[0],
    )
    grid = run_grid(inputs, points)
    truth = truth_at(trace, np.asarray(grid.t_s))
    disarm = np.array([float(p["COM_DISARM_LAND"]) for p in points])
    return run_metrics(truth, grid, disarm)


def run_sim_point(task: SimTask) -> dict[str, Any]:
    """Simulate one draw, then per airspeed path: sensors -> detector grid -> metrics."""
    from fwland.sim.scenarios import draw_scenario
    from fwland.sim.simulator import simulate
    from fwland.study.faults import maybe_inject

    t0 = time.perf_counter()
    maybe_inject(task.key)
    base, points = _points(task.profile, task.base_values, task.grid_names, task.point_values)
    trace = simulate(draw_scenario(task.airframe, task.scenario, task.seed, task.draw_index))
    out: dict[str, Any] = {"flags": {}, "metrics": {}}
    for path in task.airspeed_paths:
        m = evaluate_trace(
            trace,
            points,
            sensor=task.sensor,
            airspeed_path=path,
            profile=task.profile,
            seed=task.seed,
            base=base,
        )
        out["flags"] = {f: bool(getattr(m, f)) for f in RUN_FLAGS}
        out["metrics"][path] = metrics_record(m)
    out["elapsed_s"] = time.perf_counter() - t0
    return out


# --------------------------------------------------------------------------------------------
# Orchestration
# --------------------------------------------------------------------------------------------


def outcome_record(task: SimTask, outcome: Any) -> dict[str, Any]:
    """The run-store record of a finished task (a result dict or a TaskFailure)."""
    from fwland.sim.scenarios import draw_scenario
    from fwland.study.executors import TaskFailure

    draw = dict(draw_scenario(task.airframe, task.scenario, task.seed, task.draw_index).values)
    if isinstance(outcome, TaskFailure):
        return {"status": "failed", "failure_reason": str(outcome), "draw": draw}
    return {"status": "ok", "failure_reason": "", "draw": draw, **outcome}


ProgressFn = Callable[[int, int], None]


def run_sweep(config: SweepConfig, progress: ProgressFn | None = None) -> SweepResult:
    """Validate, simulate every point not yet in the run store, then write the reports.

    ``progress(done, total)`` is called after each stored run (and once at the start).
    Raises :class:`FwlandError` on bad input before any file is written. KeyboardInterrupt
    propagates after the workers are stopped; finished runs stay in the store for ``resume``.
    """
    from fwland.io.atomic import remove_stale, remove_temporaries
    from fwland.study.executors import make_executor
    from fwland.study.runstore import RunStore

    plan = plan_sweep(config)
    out = plan.output_dir
    with RunStore.open(out, plan.settings(), resume=config.resume) as store:
        remove_stale(out / f"{af}.json" for af in plan.airframes)
        remove_temporaries(out)
        total = plan.n_tasks
        done = len(store)
        if progress:
            progress(done, total)
        todo = plan.tasks(skip=store.completed_keys)
        if done < total:
            with make_executor(
                config.executor, config.jobs, config.scheduler, timeout_s=config.task_timeout_s
            ) as ex:
                for task, outcome in ex.imap_unordered(run_sim_point, todo):
                    store.append(task.key, outcome_record(task, outcome))
                    done += 1
                    if progress:
                        progress(done, total)
        from fwland.study.report import write_reports

        files, summaries, failures = write_reports(plan, store.sorted_records(plan.sort_key))
        store.mark_complete()
    n_failed = sum(failures.values())
    notes = tuple(
        f"{af} skipped: it flies none of the requested scenarios" for af in plan.skipped_airframes
    )
    return SweepResult(out, tuple(files), tuple(summaries), total, n_failed, failures, notes)
