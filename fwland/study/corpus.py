"""Many real logs at once (``fwland logs``): the real-world counterpart of a sweep.

Every log under the inputs is replayed with the detector PX4 ran on its vehicle and evaluated at
the same parameter points (a ``--grid``, the PX4 defaults of the swept parameters, and the log's
own values), in parallel on the sweep's executors (:func:`fwland.study.executors.make_executor`:
local processes or dask). Each log is one run of the sweep's metrics against what PX4 decided
in that flight (:mod:`fwland.study.corpus_metrics`); the reports use the sweep's aggregates,
recommendation rule and heat maps (:mod:`fwland.study.corpus_report`). Fixed-wing and
multicopter / VTOL logs go to separate tables: their parameters differ.

Inputs: log files and directories (searched recursively for ``*.ulg``). Every output names a log
by its path relative to the common directory of the inputs (POSIX separators), so the same logs
give the same files wherever they are. Logs that cannot be replayed are skipped and listed with
their one-line reason. Outputs are byte-stable (sorted by that name; no times, no absolute
paths); nothing is written until every log is done (an interrupted run writes nothing).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fwland.core.errors import FwlandError, InputFileError, ParamError
from fwland.core.params import canonical_name
from fwland.core.profiles import PROFILES
from fwland.core.profiles_mc import MC_PROFILES
from fwland.logs.dispatch import VEHICLES
from fwland.logs.replay_compare import DEFAULT_TOLERANCE_S
from fwland.study.checks import check_grid
from fwland.study.corpus_worker import DETECTORS, LogTask, run_log_task
from fwland.study.executors import make_executor
from fwland.study.tasks import TaskFailure

#: Log file suffix searched for in directories (case-insensitive).
LOG_SUFFIX = ".ulg"

ProgressFn = Callable[[int, int], None]


@dataclass(frozen=True)
class CorpusConfig:
    """What ``fwland logs`` was asked (every field checked by :func:`plan_corpus`).

    ``grid`` / ``set_values``: parameter names (any detector's) -> values; each goes to the
    detector(s) that have it (``COM_DISARM_*`` to both). ``profiles``: ``auto`` per detector
    unless a name is given (a ``px4-1.*`` one for the fixed wings, a ``px4-mc-*`` one for the
    multicopters).
    """

    inputs: tuple[str, ...]
    output_dir: str = "logs_report"
    grid: Mapping[str, Sequence[float]] = field(default_factory=dict)
    set_values: Mapping[str, float] = field(default_factory=dict)
    profiles: tuple[str, ...] = ()
    vehicle: str = "auto"
    tolerance_s: float = DEFAULT_TOLERANCE_S
    allow_truncated: bool = False
    plot: bool = True
    jobs: int | None = None
    executor: str = "process"
    scheduler: str | None = None


@dataclass(frozen=True)
class CorpusPlan:
    """The checked inputs: the logs (name, path) sorted by name, the tasks, the options."""

    config: CorpusConfig
    base: Path
    logs: tuple[tuple[str, Path], ...]
    tasks: tuple[LogTask, ...]
    grids: Mapping[str, Mapping[str, tuple[float, ...]]]
    overrides: Mapping[str, Mapping[str, float]]
    profiles: Mapping[str, str]

    @property
    def output_dir(self) -> Path:
        return Path(self.config.output_dir)


def collect_logs(inputs: Sequence[str | Path]) -> tuple[Path, tuple[tuple[str, Path], ...]]:
    """The common directory of ``inputs`` and every log under them as (relative name, path),
    sorted by name. A directory contributes its ``*.ulg`` files (recursively); a file is taken
    as given (whatever its name: a foreign file is skipped later, with its reason)."""
    if not inputs:
        raise FwlandError("fwland logs needs at least one log file or directory")
    files: list[Path] = []
    roots: list[Path] = []
    for given in inputs:
        p = Path(given)
        if p.is_dir():
            found = sorted(
                q for q in p.rglob("*") if q.suffix.lower() == LOG_SUFFIX and q.is_file()
            )
            if not found:
                raise InputFileError(f"{given}: no {LOG_SUFFIX} files in this directory")
            files += found
            roots.append(p.resolve())
        elif p.is_file():
            files.append(p)
            roots.append(p.resolve().parent)
        else:
            raise InputFileError(f"{given}: no such log file or directory")
    base = Path(os.path.commonpath([str(r) for r in roots]))
    named: dict[str, Path] = {}
    for f in files:
        name = f.resolve().relative_to(base).as_posix()
        named.setdefault(name, f)  # a log given twice (a file inside a given directory): once
    return base, tuple(sorted(named.items()))


def _known(name: str, profiles: Sequence[str]) -> bool:
    for prof in profiles:
        try:
            canonical_name(name, prof)
        except ParamError:
            continue
        return True
    return False


def split_by_detector(values: Mapping[str, Any], option: str) -> dict[str, dict[str, Any]]:
    """``values`` (name -> value) per detector: a name goes to each detector that has it in
    some release (``COM_DISARM_LAND`` to both); a name neither has is an error."""
    out: dict[str, dict[str, Any]] = {d: {} for d in DETECTORS}
    for name, v in values.items():
        fw, mc = _known(name, list(PROFILES)), _known(name, list(MC_PROFILES))
        if not (fw or mc):
            raise ParamError(
                f"{option} {name}: not a parameter of PX4's fixed-wing or multicopter land "
                "detector (list them with 'fwland params' / 'fwland params --profile px4-mc-1.16')"
            )
        if fw:
            out["fixed-wing"][name] = v
        if mc:
            out["multicopter"][name] = v
    return out


def _profiles(names: Sequence[str]) -> dict[str, str]:
    out = dict.fromkeys(DETECTORS, "auto")
    for name in names:
        if name in PROFILES:
            key = "fixed-wing"
        elif name in MC_PROFILES:
            key = "multicopter"
        else:
            known = ", ".join([*PROFILES, *MC_PROFILES])
            raise FwlandError(f"--profile {name!r}: unknown profile; choose one of {known}")
        if out[key] != "auto":
            raise FwlandError(f"--profile: two {key} profiles ({out[key]}, {name}); give one")
        out[key] = name
    return out


def plan_corpus(config: CorpusConfig) -> CorpusPlan:
    """Check every option and find the logs; raises :class:`FwlandError` (one line) before any
    log is read or any file written."""
    if config.vehicle not in VEHICLES:
        raise FwlandError(f"--vehicle {config.vehicle!r}: choose one of {', '.join(VEHICLES)}")
    if not config.tolerance_s > 0:
        raise FwlandError(f"--tolerance must be > 0 s, got {config.tolerance_s!r}")
    if config.jobs is not None and config.jobs < 1:
        raise FwlandError(f"--jobs {config.jobs}: must be at least 1 (or leave it out)")
    out = Path(config.output_dir)
    if out.exists() and not out.is_dir():
        raise FwlandError(f"-o {out}: exists and is not a directory")
    check_grid({k: tuple(v) for k, v in config.grid.items()})
    grids = split_by_detector(config.grid, "--grid")
    overrides = split_by_detector(config.set_values, "--set")
    profiles = _profiles(config.profiles)
    base, logs = collect_logs(config.inputs)
    tasks = tuple(
        LogTask(
            path=str(path),
            name=name,
            vehicle=config.vehicle,
            profiles=tuple(profiles.items()),
            overrides=tuple((d, tuple(v.items())) for d, v in overrides.items()),
            grids=tuple((d, tuple((n, tuple(x)) for n, x in g.items())) for d, g in grids.items()),
            tolerance_s=config.tolerance_s,
            allow_truncated=config.allow_truncated,
        )
        for name, path in logs
    )
    return CorpusPlan(
        config,
        base,
        logs,
        tasks,
        {d: {n: tuple(x) for n, x in g.items()} for d, g in grids.items()},
        overrides,
        profiles,
    )


@dataclass(frozen=True)
class CorpusResult:
    """What a corpus run found and wrote."""

    output_dir: Path
    records: tuple[Mapping[str, Any], ...]  # one per log, sorted by name
    files: tuple[Path, ...]
    summaries: tuple[Mapping[str, Any], ...]  # one per detector table

    @property
    def skipped(self) -> tuple[Mapping[str, Any], ...]:
        return tuple(r for r in self.records if r["status"] != "ok")


def _failed(task: LogTask, failure: TaskFailure) -> dict[str, Any]:
    """A log whose task failed outside the replay's own checks (a bug, a timeout, a dead
    worker): listed with the reason, like a skipped one."""
    from fwland.study.corpus_worker import sha256_of

    try:
        sha, size = sha256_of(task.path)
    except OSError:
        sha, size = "", 0
    reason = " ".join(str(failure).replace(task.path, task.name).split())
    return {"name": task.name, "status": "failed", "reason": reason, "detector": "",
            "sha256": sha, "bytes": size}  # fmt: skip


def run_corpus(config: CorpusConfig, progress: ProgressFn | None = None) -> CorpusResult:
    """Plan, replay every log on the executor, then write the reports (module docstring).

    ``progress(done, total)`` after each log (and once at the start). KeyboardInterrupt
    propagates after the workers are stopped; nothing is written then.
    """
    from fwland.study.corpus_report import write_corpus_reports

    plan = plan_corpus(config)
    total = len(plan.tasks)
    if progress:
        progress(0, total)
    records: dict[str, Mapping[str, Any]] = {}
    with make_executor(config.executor, config.jobs, config.scheduler) as ex:
        for task, outcome in ex.imap_unordered(run_log_task, plan.tasks):
            rec = _failed(task, outcome) if isinstance(outcome, TaskFailure) else outcome
            records[task.name] = rec
            if progress:
                progress(len(records), total)
    ordered = tuple(records[name] for name, _p in plan.logs)
    files, summaries = write_corpus_reports(plan, ordered)
    return CorpusResult(plan.output_dir, ordered, tuple(files), tuple(summaries))
