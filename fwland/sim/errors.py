"""Why a simulated flight produced no trace: sweeps record these as failed runs (they are not
user errors, :class:`fwland.core.errors.FwlandError`)."""


class SimulationError(RuntimeError):
    """A JSBSim run that could not produce a trace (sweeps record it as a failed run)."""


class SimulationDiverged(SimulationError):  # noqa: N818 (name fixed by the contract)
    """The flight model produced NaN or a blown-up state."""


class SimulationTimeout(SimulationError):  # noqa: N818 (name fixed by the contract)
    """The run exceeded its wall-clock budget (``timeout_s``)."""
