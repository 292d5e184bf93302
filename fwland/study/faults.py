"""Test-only fault injection for the sweep's simulation task (issue 6 end-to-end tests).

The sweep's per-run task calls :func:`maybe_inject` with its run key (e.g. ``"zagi/approach/3"``)
before it simulates. Nothing happens unless the environment variable ``FWLAND_TEST_FAULT`` is
set, so production runs are unaffected; the variable reaches local worker processes because
they inherit the environment (a remote dask cluster does not see it).

``FWLAND_TEST_FAULT`` is a ``;``-separated list of ``KIND@PATTERN`` (``fnmatch`` on the key):

* ``diverge``: raise :class:`fwland.sim.errors.SimulationDiverged`, as a NaN state in JSBSim
would.
* ``raise``: raise ``RuntimeError("injected fault")``.
* ``exit``: the worker process dies (``os._exit(70)``) on every attempt.
* ``exit_once``: the worker dies on the first attempt only (needs ``FWLAND_TEST_FAULT_DIR``, a
  directory where a marker per key remembers the attempt).
* ``kill``: SIGKILL the process running the task (a worker process, for every ``--jobs``).
* ``sleep``: sleep ``FWLAND_TEST_FAULT_SLEEP_S`` seconds (default 30) before the flight, so a
  test can act while the workers are busy.

Example: ``FWLAND_TEST_FAULT="diverge@zagi/approach/1;exit_once@x8/*/0"``.
"""

from __future__ import annotations

import fnmatch
import hashlib
import os
import signal
import time
from pathlib import Path

from fwland.sim.errors import SimulationDiverged

FAULT_ENV = "FWLAND_TEST_FAULT"
FAULT_DIR_ENV = "FWLAND_TEST_FAULT_DIR"
FAULT_SLEEP_ENV = "FWLAND_TEST_FAULT_SLEEP_S"
FAULT_KINDS = ("diverge", "raise", "exit", "exit_once", "kill", "sleep")


def injected_fault(key: str) -> str | None:
    """The fault kind ``FWLAND_TEST_FAULT`` asks for run ``key``, or ``None``."""
    spec = os.environ.get(FAULT_ENV, "")
    for item in filter(None, (s.strip() for s in spec.split(";"))):
        kind, _, pattern = item.partition("@")
        if kind in FAULT_KINDS and fnmatch.fnmatchcase(key, pattern or "*"):
            return kind
    return None


def maybe_inject(key: str) -> None:
    """Raise or die as ``FWLAND_TEST_FAULT`` asks for run ``key``; a no-op when it is unset."""
    kind = injected_fault(key)
    if kind is None:
        return
    if kind == "diverge":
        raise SimulationDiverged(f"injected divergence in run {key} (NaN state)")
    if kind == "raise":
        raise RuntimeError(f"injected fault in run {key}")
    if kind == "exit":
        os._exit(70)
    if kind == "exit_once":
        marker_dir = Path(os.environ.get(FAULT_DIR_ENV, "."))
        marker = marker_dir / f"fault-{hashlib.sha256(key.encode()).hexdigest()[:16]}"
        if not marker.exists():
            marker.touch()
            os._exit(70)
    if kind == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    if kind == "sleep":
        time.sleep(float(os.environ.get(FAULT_SLEEP_ENV, "30")))
