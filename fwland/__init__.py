"""fwland: tune PX4's fixed-wing land detector with simulated and real flights.

See README.md for the two commands that matter, ``../shared/SPEC.md`` for what is computed.
"""

__version__ = "0.1.0"
