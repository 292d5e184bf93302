"""From a true flight to what PX4's land detector sees, pure and seeded.

Sensor settings and faults (:mod:`~fwland.sensing.config`), the pitot, IMU and velocity models
(:mod:`~fwland.sensing.sensors`), the two airspeed paths (:mod:`~fwland.sensing.estimation`: PX4's
own chain and a Kalman filter), and the trace -> detector-cycle table step
(:mod:`~fwland.sensing.cycles`). Stdlib, numpy and filterpy only, no files. It may import
fwland.core and fwland.detector.
"""
