"""Input checks the CLI runs before any work starts (issue 6, DESIGN rule 9).

Each check raises :class:`fwland.core.errors.FwlandError` with one line saying what is wrong (the
value and the option it came from), and how to fix it (the closest valid names, the range, the
command that lists valid choices). None of them writes a file: :func:`check_output_dir` probes
writability with a temporary file it removes, and does not create the directory.

Parameter names, ranges, ``--set``/``--grid`` syntax and ``.params`` parsing belong to
:mod:`fwland.core.params`; these helpers add the checks around them (choices, empty grids, counts,
files, directories, scheduler addresses).
"""

from __future__ import annotations

import difflib
import os
import re
import stat
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

from fwland.core.errors import FwlandError, InputFileError
from fwland.io.files import file_kind

#: grids larger than this are refused (a typo like STEP=0.0001 would take days)
MAX_GRID_POINTS = 100_000
#: sweeps of more flights than this are refused (--runs 10**12 would run until killed; 100 000
#: flights are about a day on a 100-core cluster and a run store of several GB)
MAX_FLIGHTS = 100_000
#: more local worker processes than this are refused (each is a Python process with JSBSim)
MAX_JOBS = 1024
_SCHEDULER_RE = re.compile(
    r"^(?:(tcp|tls|ucx|ws|wss|inproc)://)?(\[[0-9a-fA-F:]+\]|[^\s:/\[\]]+)(:\d{1,5})?/?$"
)


def closest(name: str, choices: Iterable[str], n: int = 3) -> list[str]:
    """Up to ``n`` of ``choices`` closest to ``name`` (case-insensitive), best first."""
    by_lower: dict[str, str] = {}
    for c in choices:
        by_lower.setdefault(c.lower(), c)
    matches = difflib.get_close_matches(name.lower(), list(by_lower), n=n, cutoff=0.5)
    return [by_lower[m] for m in matches]


def _listing(choices: Sequence[str], list_command: str | None) -> str:
    text = f"valid: {', '.join(choices)}"
    return f"{text} (list them with `{list_command}`)" if list_command else text


def check_choice(
    value: str,
    choices: Sequence[str],
    *,
    what: str,
    option: str,
    list_command: str | None = None,
) -> str:
    """``value`` if it is one of ``choices`` (a case-insensitive match gives the canonical one)."""
    if value in choices:
        return value
    folded = [c for c in choices if c.lower() == value.lower()]
    if len(folded) == 1:
        return folded[0]
    near = closest(value, choices)
    hint = f"; did you mean {' or '.join(repr(m) for m in near)}?" if near else ""
    raise FwlandError(
        f"{option} {value!r}: unknown {what}{hint} {_listing(list(choices), list_command)}"
    )


def check_choices(
    values: Iterable[str],
    choices: Sequence[str],
    *,
    what: str,
    option: str,
    list_command: str | None = None,
) -> tuple[str, ...]:
    """Each of ``values`` checked by :func:`check_choice`; duplicates dropped, order kept."""
    out: dict[str, None] = {}
    for v in values:
        out[check_choice(v, choices, what=what, option=option, list_command=list_command)] = None
    return tuple(out)


def check_count(value: int, *, option: str, minimum: int = 1, maximum: int | None = None) -> int:
    """An integer option such as ``--runs`` or ``--jobs`` within ``[minimum, maximum]``."""
    if value < minimum or (maximum is not None and value > maximum):
        upper = f" and at most {maximum}" if maximum is not None else ""
        raise FwlandError(f"{option} {value}: must be at least {minimum}{upper}")
    return value


def check_flights(runs: int, families: int, *, max_flights: int = MAX_FLIGHTS) -> int:
    """``runs`` draws of ``families`` (airframe, scenario) pairs are not an absurd number of
    flights; returns the number of flights."""
    flights = runs * families
    if flights > max_flights:
        raise FwlandError(
            f"--runs {runs}: {runs} draws x {families} airframe/scenario pairs = {flights} "
            f"flights, more than {max_flights}; use fewer --runs (or fewer --airframe/--scenario)"
        )
    return flights


def jobs_note(jobs: int | None, tasks: int, cores: int | None) -> str | None:
    """A note when ``--jobs`` asks for more worker processes than there are cores or flights."""
    if jobs is None or cores is None:
        return None
    if jobs > tasks:
        return f"--jobs {jobs}: only {tasks} flight(s) to run, so {tasks} worker process(es)"
    if jobs > cores:
        return f"--jobs {jobs} on {cores} cores: the worker processes share the cores"
    return None


def check_grid(
    grid: Mapping[str, Sequence[float]],
    *,
    option: str = "--grid",
    max_points: int = MAX_GRID_POINTS,
) -> int:
    """Every axis of a parsed grid has values and the product is not absurd; returns its size."""
    size = 1
    for name, values in grid.items():
        if len(values) == 0:
            raise FwlandError(
                f"{option} {name}: the range gives no values; use START:STOP:STEP with "
                "START <= STOP and STEP > 0, or a list V1,V2,..."
            )
        size *= len(values)
    if size > max_points:
        axes = " x ".join(f"{len(v)} {n}" for n, v in grid.items())
        raise FwlandError(
            f"{option}: {axes} = {size} grid points, more than {max_points}; use a coarser STEP"
        )
    return size


def check_input_file(
    path: str | os.PathLike[str], *, option: str, hint: str = "give a file"
) -> Path:
    """An existing, readable regular file (not a directory, device, FIFO or socket)."""
    p = Path(path)
    try:
        mode = os.stat(p).st_mode
    except FileNotFoundError:
        raise InputFileError(f"{option} {p}: no such file") from None
    except OSError as exc:
        raise InputFileError(f"{option} {p}: cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(mode):
        raise InputFileError(f"{option} {p}: it is {file_kind(mode)}, not a regular file; {hint}")
    try:
        with open(p, "rb"):
            pass
    except OSError as exc:
        raise InputFileError(f"{option} {p}: cannot be read ({exc.strerror})") from None
    return p


def check_output_dir(path: str | os.PathLike[str], *, option: str = "-o") -> Path:
    """``path`` is, or can be created as, a writable directory. Creates nothing, leaves nothing."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise FwlandError(f"{option} {p}: exists and is not a directory; choose a directory")
    existing = p
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise FwlandError(
            f"{option} {p}: cannot create it, {existing} is a file; choose another directory"
        )
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".fwland-write-test-")
    except OSError as exc:
        where = "" if existing == p else f" (its parent {existing} is not writable)"
        raise FwlandError(
            f"{option} {p}: cannot write there{where}: {exc.strerror}; choose another directory "
            "or fix its permissions"
        ) from None
    os.close(fd)
    os.unlink(probe)
    return p


def check_scheduler_address(address: str, *, option: str = "--scheduler") -> str:
    """A dask scheduler address like ``tcp://host:8786`` (scheme and port optional)."""
    if not _SCHEDULER_RE.match(address.strip()):
        raise FwlandError(
            f"{option} {address!r}: not a scheduler address; use tcp://HOST:PORT "
            "(e.g. tcp://10.0.0.5:8786, as printed by `dask scheduler`)"
        )
    return address.strip()


def check_seed(seed: int, *, option: str = "--seed") -> int:
    """A seed fwland.core.seeding accepts (0 <= seed < 2**63)."""
    if not 0 <= seed < 2**63:
        raise FwlandError(f"{option} {seed}: must be between 0 and 2**63 - 1")
    return seed
