"""Per-run detection metrics (docs/metrics.md): the truth of one flight and a detector grid's output
in, one number per metric and parameter point out. Pure numpy, no files: a study (over simulated
flights or logs) aggregates them. :mod:`~fwland.metrics.truth` resamples the truth,
:mod:`~fwland.metrics.definitions` names the metrics, :mod:`~fwland.metrics.reference` reads like
the definitions and :mod:`~fwland.metrics.fast` is the sparse form sweeps use (tested equal).

The evidence behind them (docs/evidence.md), pure numpy/scipy: :mod:`~fwland.metrics.margins` (on
:mod:`~fwland.metrics.margin_axes`) the continuous margin of every run to every bad event,
:mod:`~fwland.metrics.rates` rates with exact and weighted bounds, :mod:`~fwland.metrics.tails`
the extreme-value tail of the margins, :mod:`~fwland.metrics.importance` cross-entropy
importance sampling of the scenario drivers, :mod:`~fwland.metrics.coverage` the synthetic check
of the bounds and :mod:`~fwland.metrics.evidence` the recommendation's default risk target
(the rule is :mod:`fwland.study.recommend`'s).

It may import fwland.core and fwland.detector.
"""
