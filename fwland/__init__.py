"""fwland: tune PX4's fixed-wing land detector with simulated and real flights.

The packages follow the data flow, each importing only the ones before it (its ``__init__``
says which; ``tests/unit/test_layering.py`` enforces it):

- :mod:`fwland.core`: PX4 parameters and profiles (declared once), parameter grids, errors,
  seeding, the flight trace and its run key;
- :mod:`fwland.detector`: PX4's land detector, auto-disarm and launch detection (pure);
- :mod:`fwland.sensing` and :mod:`fwland.metrics`: simulated sensors to detector inputs, and
  per-run metrics (pure);
- :mod:`fwland.io`: files (atomic writes, JSON, CSV formats, ``.params``, plots);
- :mod:`fwland.sim` (JSBSim flights) and :mod:`fwland.logs` (PX4 logs), side by side;
- :mod:`fwland.study`: sweeps, executors, the run store, reports and the recommendation;
- :mod:`fwland.cli`: the ``fwland`` command.

README.md has the two commands that matter; ``docs/`` explains what is computed and why
(``docs/architecture.md``: this layout).
"""

__version__ = "0.1.0"
