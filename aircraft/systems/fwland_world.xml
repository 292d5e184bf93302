<?xml version="1.0"?>
<!--
  fwland world system, shared by every fwland model (<system file="../systems/fwland_world"/>:
  JSBSim finds it relative to the model's folder, so aircraft/<model>/ needs aircraft/systems/
  beside it). Runs inside JSBSim every physics step: the mean wind at the centre of gravity's
  height by the neutral log law

      u(h) = u10 ln(max(h, z0') / z0) / ln(10 m / z0),   z0' = 1.0001 z0 (never exactly 0),

  written to atmosphere/wind-mag-fps; FGWinds keeps the direction (atmosphere/psiw-rad, the
  direction the air moves to) and reads it on the next step (1/600 s later near the ground,
  1/200 s in free flight: docs/world.md "Integration"). One function:
  this runs at every step of every flight (scripts/bench_sim.py).

  Inputs (set once per run by fwland.sim.session.set_environment): fwland/wind/u10-fps,
  fwland/wind/z0-ft, fwland/wind/inv-ln-ref (1 / ln(10 m / z0)). JSBSim's turbulence below
  20 ft, fwland's own surface-layer turbulence and the gusts are written per sample by the
  simulator (fwland/sim/loop.py). See docs/world.md.
-->
<system name="fwland world">
  <property value="0">fwland/wind/u10-fps</property>
  <property value="0.1">fwland/wind/z0-ft</property>
  <property value="0.1736">fwland/wind/inv-ln-ref</property>
  <channel name="fwland wind">
    <fcs_function name="fwland log law wind">
      <function>
        <product>
          <property>fwland/wind/u10-fps</property>
          <property>fwland/wind/inv-ln-ref</property>
          <ln><quotient>
            <max>
              <property>position/h-agl-ft</property>
              <product><value>1.0001</value><property>fwland/wind/z0-ft</property></product>
            </max>
            <property>fwland/wind/z0-ft</property>
          </quotient></ln>
        </product>
      </function>
      <output>atmosphere/wind-mag-fps</output>
    </fcs_function>
  </channel>
</system>
