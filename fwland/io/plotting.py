"""The one matplotlib entry point: every figure fwland writes (``flight.png``, ``replay.png``,
the sweep's heat maps) gets pyplot from :func:`pyplot`, on the non-interactive Agg backend, so
no display is needed and importing fwland never imports matplotlib (the ``plot`` extra)."""

from __future__ import annotations

import importlib.util
from typing import Any

from fwland.core.errors import FwlandError

#: How to install the optional plotting dependency.
PLOT_INSTALL_HINT = 'pip install "fwland[plot]"'


def have_matplotlib() -> bool:
    """Whether the ``plot`` extra is installed (figures are skipped, CSVs still written)."""
    return importlib.util.find_spec("matplotlib") is not None


def pyplot(what: str = "plotting", hint: str = "") -> Any:
    """``matplotlib.pyplot`` on the Agg backend; :class:`FwlandError` naming ``what`` needs it
    (and ``hint``, e.g. the option that skips the figure) when matplotlib is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ModuleNotFoundError as exc:
        raise FwlandError(f"{what} needs matplotlib: {PLOT_INSTALL_HINT}{hint}") from exc
    return plt
