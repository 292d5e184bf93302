"""Per-run detection metrics (SPEC 8): the truth of one flight and a detector grid's output in,
one number per metric and parameter point out. Pure numpy, no files: a study (over simulated
flights or logs) aggregates them. :mod:`~fwland.metrics.truth` resamples the truth,
:mod:`~fwland.metrics.definitions` names the metrics, :mod:`~fwland.metrics.reference` reads like
the definitions and :mod:`~fwland.metrics.fast` is the sparse form sweeps use (tested equal). It
may import fwland.core.
"""
