"""Writing and reading files, once for everyone: atomic writes (:mod:`~fwland.io.atomic`), the
one JSON-safe conversion (:mod:`~fwland.io.jsonsafe`), the named CSV number formats
(:mod:`~fwland.io.csvformat`), the one matplotlib entry point (:mod:`~fwland.io.plotting`),
QGroundControl ``.params`` files (:mod:`~fwland.io.paramsfile`) and the detector-cycle CSV of
``fwland detect`` (:mod:`~fwland.io.cyclecsv`; the multicopter one in
:mod:`~fwland.io.mc_cyclecsv`). The pure stages never import it; the stages that
write files (sim, logs, study, cli) do. It may import fwland.core and fwland.detector.
"""
