"""Studies over many flights: the typed sweep plan and its input checks
(:mod:`~fwland.study.plan`, :mod:`~fwland.study.checks`), the per-flight worker
(:mod:`~fwland.study.worker`), running it (:mod:`~fwland.study.sweep`) on an executor
(:mod:`~fwland.study.executors`: in-process, :mod:`~fwland.study.process_pool` or
:mod:`~fwland.study.dask_pool`, with failures as data by :mod:`~fwland.study.tasks`), the
append-only run store (:mod:`~fwland.study.runstore`), aggregation and the recommendation
(:mod:`~fwland.study.aggregate`, :mod:`~fwland.study.recommend`) and the report files
(:mod:`~fwland.study.report`, :mod:`~fwland.study.report_tables`,
:mod:`~fwland.study.report_figures`). The test-only fault injection of the executors lives here
too (:mod:`~fwland.study.faults`). It may import fwland.core, fwland.detector, fwland.sensing,
fwland.metrics, fwland.io, fwland.sim and fwland.logs.
"""
