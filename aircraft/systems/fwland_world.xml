<?xml version="1.0"?>
<!--
  fwland world system, shared by every fwland model (<system file="../systems/fwland_world"/>:
  JSBSim finds it relative to the model's folder, so aircraft/<model>/ needs aircraft/systems/
  beside it). Runs inside JSBSim every physics step:

  - mean wind at the centre of gravity's height by the neutral log law
      u(h) = u10 ln(max(h, z0) / z0) / ln(10 m / z0)
    along the direction the air moves to, written to atmosphere/wind-north|east-fps (FGWinds
    reads it on the next step, i.e. 1/600 s later);
  - JSBSim's Milspec turbulence faded out below 20 ft: its 20 ft wind is the log-law wind at
    20 ft times sqrt(s), s = (h - 10 ft) / 10 ft clipped to [0, 1] (JSBSim clamps its height
    functions at 10 ft; fwland's own surface-layer turbulence takes over below, written by the
    simulator to atmosphere/gust-*-fps together with the 1-cosine gusts).

  Inputs (set once per run by fwland.sim.session.set_environment): fwland/wind/u10-fps,
  fwland/wind/z0-ft, fwland/wind/to-north, fwland/wind/to-east (unit vector),
  fwland/wind/w20-fps (the Milspec 20 ft wind when turbulence is on, else 0).
  Outputs also readable: fwland/wind/factor (u(h)/u10), fwland/wind/turbulence-weight.
  See docs/world.md.
-->
<system name="fwland world">
  <property value="0">fwland/wind/u10-fps</property>
  <property value="0.1">fwland/wind/z0-ft</property>
  <property value="1">fwland/wind/to-north</property>
  <property value="0">fwland/wind/to-east</property>
  <property value="0">fwland/wind/w20-fps</property>
  <channel name="fwland wind">
    <fcs_function name="fwland log law factor">
      <function>
        <quotient>
          <ln><quotient>
            <max><property>position/h-agl-ft</property><property>fwland/wind/z0-ft</property></max>
            <property>fwland/wind/z0-ft</property>
          </quotient></ln>
          <ln><quotient><value>32.80839895</value><property>fwland/wind/z0-ft</property></quotient></ln>
        </quotient>
      </function>
      <output>fwland/wind/factor</output>
    </fcs_function>
    <fcs_function name="fwland wind north">
      <function>
        <product>
          <property>fwland/wind/u10-fps</property><property>fwland/wind/factor</property>
          <property>fwland/wind/to-north</property>
        </product>
      </function>
      <output>atmosphere/wind-north-fps</output>
    </fcs_function>
    <fcs_function name="fwland wind east">
      <function>
        <product>
          <property>fwland/wind/u10-fps</property><property>fwland/wind/factor</property>
          <property>fwland/wind/to-east</property>
        </product>
      </function>
      <output>atmosphere/wind-east-fps</output>
    </fcs_function>
    <fcs_function name="fwland turbulence weight">
      <function>
        <sqrt><min><value>1</value><max><value>0</value>
          <product><value>0.1</value><difference><property>position/h-agl-ft</property><value>10</value></difference></product>
        </max></min></sqrt>
      </function>
      <output>fwland/wind/turbulence-weight</output>
    </fcs_function>
    <fcs_function name="fwland milspec wind">
      <function>
        <product><property>fwland/wind/w20-fps</property><property>fwland/wind/turbulence-weight</property></product>
      </function>
      <output>atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps</output>
    </fcs_function>
  </channel>
</system>
