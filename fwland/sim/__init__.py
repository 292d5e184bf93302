"""Simulated flights in JSBSim: the airframe registry (:mod:`~fwland.sim.airframes`), scenario
families and their typed Monte Carlo draws (:mod:`~fwland.sim.draws`,
:mod:`~fwland.sim.scenarios`), the world near the ground (:mod:`~fwland.sim.world`), the pilot
(:mod:`~fwland.sim.pilot` and the per-scenario pilots), the JSBSim session (the only jsbsim
importer, :mod:`~fwland.sim.session`), the stepping loop and the trace it records, and one flight
to files (:mod:`~fwland.sim.flight`). Importing the package (or the registry and draws) does not
import jsbsim. It may import fwland.core, fwland.detector, fwland.sensing and fwland.io.
"""
