"""The core every stage stands on: PX4's parameters and detector profiles, declared once
(:mod:`~fwland.core.profiles` holds the one parameter table: unit, MAVLink type, description and
each release's default and range), validated parameter sets (:mod:`~fwland.core.params`),
``--set``/``--grid`` text and the one grid expansion (:mod:`~fwland.core.grid`), the errors users
see (:mod:`~fwland.core.errors`), seeded random streams (:mod:`~fwland.core.seeding`), the
simulated flight :class:`~fwland.core.trace.Trace` with its typed run key
(:mod:`~fwland.core.trace`) and the array helpers shared by every table
(:mod:`~fwland.core.arrays`: array types, shape-checked structs, the one zero-order hold). Pure:
stdlib and numpy, no files, no clocks, no printing. It may import no other fwland package.
"""
