<?xml version="1.0"?>
<!--
  fwland JSBSim model: Aerosonde, 2.9 m conventional UAV (11 kg), runway take-off and landing
  on an added tricycle gear.

  SOURCES
  - R. W. Beard and T. W. McLain, "Small Unmanned Aircraft: Theory and Practice", Princeton 2012,
    ch. 4 (model structure: linear coefficients, stall blend eq. 4.10, drag polar eq. 4.11, rate
    terms p b/2V, q c/2V), with the revised Aerosonde parameter set (11 kg) used with the book's
    second edition and its supplement (mavsim): mass, inertia, aerodynamic coefficients, the
    electric motor and the propeller curves (fwland docs/airframes.md).

  ASSUMPTIONS (every one, with the reason)
  - The real Aerosonde has no wheels; fwland adds a tricycle gear so the runway case exists:
    BOGEY nose wheel (-0.45, 0, -0.28) m, steerable +-20 deg, no brake; BOGEY main wheels
    (0.08, -+0.30, -0.28) m with LEFT/RIGHT brakes (structural frame: x aft, y right, z up, origin at
    the CG). Mains 0.08 m behind the CG carry about 85 % of the weight. Springs 5000 N/m mains,
    3000 N/m nose, damping 120 / 80 N s/m (about 1 cm static compression; a 1.5 m/s sink
    touchdown peaks at about 4-6 g).
    Wheel friction as written: static 0.8, dynamic 0.5, rolling 0.03 (docs/airframes.md small wheels on
    asphalt). STRUCTURE contacts: tail (1.15, 0, -0.05) (tail strike above about 12 deg pitch on
    the mains), wingtips (0.05, -+1.45, 0) (tip strike at about 14 deg bank on a main wheel) and a
    belly point (0, 0, -0.12) for gear-collapse cases; spring 4000 N/m, damping 100 N s/m,
    friction 0.5 / 0.35.
  - Braking: only the mains brake, so a full-brake stop from V takes about 1.5 x V^2/(2 mu g):
    86 % of the weight on the mains and load transfer to the nose wheel (CG 0.28 m high,
    wheelbase 0.53 m); see tests/integration/test_aircraft.py.
  - Stall: blend midpoint a0 = 0.2443 rad (14 deg), M = 50 (docs/airframes.md gives 12-15 deg; the
    published 27 deg is not used). With the flat plate C_L peaked at 11.3 deg, C_L max 1.23: predicted
    1 g stall speed 16.2 m/s at 11 kg, sea level (docs/airframes.md: about 15-18 m/s). The elevator (+-30 deg)
    can just hold that angle of attack (C_m0 + C_ma a = -0.53 at 11.3 deg).
    Post-stall lift: a plateau (Viterna and Corrigan
    1982, C_L = A1 sin 2a + A2 cos^2 a / sin a, A1 = C_Dmax/2, C_Dmax = 1.11 + 0.018 AR, A2 so that
    it is 0.8 x the attached-flow C_L max at a0; docs/airframes.md), not Beard's flat plate 2 sign(a)
    sin^2 a cos a, which lost 73 % of the lift between 12.7 and 20 deg. fwland also adds
    sigma * C_Dmax sin^2 a to the drag (post-stall drag). Ground effect on induced drag and lift
    (McCormick phi, Helmbold slope; switch fwland/aero/ground-effect, on).
  - Drag: Beard's polar C_D = C_Dp + (C_L0 + C_La a)^2 / (pi e AR) with C_Dp = the published
    C_D0 = 0.043, e = 0.9, AR = b^2/S = 15.24 (pi e AR = 43.10), instead of the linear
    C_D0 + C_Da a, which turns negative at negative alpha. Elevator drag C_Dde |de| (0.0135).
  - Lift and drag are resolved in the stability axes (rotation by alpha only, as Beard eq. 4.19):
    X = qS(-C_D cos a + C_L sin a), Z = qS(-C_D sin a - C_L cos a); side force and moments are body
    axes. Aerodynamic reference point = CG (the coefficients are about the CG). C_Yp = C_Yr = 0.
  - Controls: elevator, aileron, rudder each +-30 deg at 200 deg/s (assumed). Beard's signs:
    positive de = trailing edge down (nose down), positive da = roll right, positive dr = nose
    left (C_n_dr < 0).
  - Propulsion: engine/aerosonde_motor.xml (KV 145, R 0.042 ohm, i0 1.5 A, 44.4 V) driving
    engine/aerosonde_prop.xml (20 in, Beard's C_T(J), C_Q(J)), docs/airframes.md: about 85 N static,
    38 N at 25 m/s. Pusher behind the wing, thrust line through the CG (assumed).

  MEASURED (jsbsim 1.3.3, dt 1/400 s, sea level; tests/integration/test_aircraft.py)
  - Static thrust 81.9 N at full throttle (6210 rpm; the docs/airframes.md motor/propeller equations
    give 81.9 N at 6214 rpm, and 36.6 N at 25 m/s). Level trim at 25 m/s: throttle 0.78,
    alpha 3.1 deg, elevator cmd -0.26; at 21 m/s: throttle 0.67, alpha 5.4 deg, elevator -0.47.
  - Idle slow-down stall (C_L max) at 15.46 m/s (published about 15-18 m/s; C_L max 1.36 with the
    post-stall plateau, 16.1 m/s with the flat plate).
  - Runway takeoff (docs/scenarios.md): lift-off at 1.3-1.55 x stall after a 45-55 m roll.
  - Full main-wheel braking from 10 m/s at mu 0.5: 15.0 m (load-transfer estimate 15.0 m).
  - JSBSim step: stable at 1/100 s and finer (1/50 s diverges); use 1/400 s (or 1/200 s).
    Bare run(): ~1.5e5 steps/s.

  PER-RUN FRICTION (what the simulator writes, verified on jsbsim 1.3.3)
  - Wheels (BOGEY, i = 0..2): gear/unit[i]/static_friction_coeff, dynamic_friction_coeff,
    rolling_friction_coeff (read-write). JSBSim's braking force coefficient is
    rolling + brake_cmd * (static - rolling) (no locked-wheel skid model), so a fully braked
    rollout decelerates with the static coefficient: write the drawn braking mu there.
  - STRUCTURE (i = 3..6): contact/unit[i]/static_friction_coeff, dynamic_friction_coeff.
  - ground/static-friction-factor and ground/rolling_friction-factor scale all contacts.

  PROPERTIES FOR THE SIMULATOR / AUTOPILOT
  - fcs/throttle-cmd-norm (0..1), fcs/elevator-cmd-norm (-1..1, +1 = nose down),
    fcs/aileron-cmd-norm (-1..1, +1 = roll right), fcs/rudder-cmd-norm (-1..1, +1 = nose left),
    fcs/left-brake-cmd-norm, fcs/right-brake-cmd-norm (0..1), fcs/steer-cmd-norm (nose wheel).
    Positions: fcs/elevator-pos-rad, fcs/aileron-pos-rad, fcs/rudder-pos-rad.
  - Contacts, index i in this order: 0 nose_wheel, 1 left_main_wheel, 2 right_main_wheel
    (BOGEY: gear/unit[i]/...), 3 tail, 4 left_wingtip, 5 right_wingtip, 6 belly
    (STRUCTURE: contact/unit[i]/...). WOW, AGL-ft, compression-ft under those prefixes;
    fwland/load-<name>-n (normal load in N, computed below from spring and damping).
  - External forces as the flying wings (not used by the runway scenarios):
    external_reactions/hold (LOCAL, lbf), external_reactions/throw (BODY, lbf),
    external_reactions/hold-moment (BODY, lbf ft, axis l|m|n, magnitude-lbsft).
-->
<fdm_config name="aerosonde" version="2.0" release="ALPHA"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author>fwland</author>
    <description>Aerosonde UAV with added tricycle gear (Beard and McLain, revised 11 kg set)</description>
    <reference refID="Beard2012" author="Beard and McLain" title="Small Unmanned Aircraft: Theory and Practice" date="2012"/>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> 0.55 </wingarea>
    <wingspan unit="M"> 2.8956 </wingspan>
    <chord unit="M"> 0.18994 </chord>
    <location name="AERORP" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
    <location name="EYEPOINT" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
    <location name="VRP" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
  </metrics>

  <!-- negated_crossproduct_inertia="false": ixz is Beard's Jxz as is (docs/airframes.md), verified by the
       roll/yaw coupling test: a pure roll moment gives r_dot / p_dot = Jxz / Jz > 0. -->
  <mass_balance negated_crossproduct_inertia="false">
    <ixx unit="KG*M2"> 0.8244 </ixx>
    <iyy unit="KG*M2"> 1.135 </iyy>
    <izz unit="KG*M2"> 1.759 </izz>
    <ixy unit="KG*M2"> 0 </ixy>
    <ixz unit="KG*M2"> 0.1204 </ixz>
    <iyz unit="KG*M2"> 0 </iyz>
    <emptywt unit="KG"> 11.0 </emptywt>
    <location name="CG" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
  </mass_balance>

  <ground_reactions>
    <contact type="BOGEY" name="nose_wheel">
      <location unit="M"> <x>-0.45</x> <y>0</y> <z>-0.28</z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 80 </damping_coeff>
      <max_steer unit="DEG"> 20 </max_steer>
      <brake_group> NONE </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="left_main_wheel">
      <location unit="M"> <x>0.08</x> <y>-0.3</y> <z>-0.28</z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> 5000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 120 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> LEFT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="right_main_wheel">
      <location unit="M"> <x>0.08</x> <y>0.3</y> <z>-0.28</z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> 5000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 120 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> RIGHT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="STRUCTURE" name="tail">
      <location unit="M"> <x>1.15</x> <y>0</y> <z>-0.05</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 4000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="left_wingtip">
      <location unit="M"> <x>0.05</x> <y>-1.45</y> <z>0.0</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 4000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="right_wingtip">
      <location unit="M"> <x>0.05</x> <y>1.45</y> <z>0.0</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 4000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="belly">
      <location unit="M"> <x>0.0</x> <y>0</y> <z>-0.12</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 4000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
  </ground_reactions>

  <external_reactions>
    <force name="hold" frame="LOCAL" unit="LBS">
      <location unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
      <direction> <x>0</x> <y>0</y> <z>-1</z> </direction>
    </force>
    <force name="throw" frame="BODY" unit="LBS">
      <location unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
      <direction> <x>1</x> <y>0</y> <z>0</z> </direction>
    </force>
    <moment name="hold-moment" frame="BODY" unit="LBSFT">
      <direction> <x>1</x> <y>0</y> <z>0</z> </direction>
    </moment>
  </external_reactions>

  <propulsion>
    <engine file="aerosonde_motor">
      <thruster file="aerosonde_prop">
        <location unit="M"> <x>0.50</x> <y>0</y> <z>0</z> </location>
        <orient unit="DEG"> <roll>0</roll> <pitch>0</pitch> <yaw>0</yaw> </orient>
        <sense> 1 </sense>
      </thruster>
    </engine>
  </propulsion>

  <flight_control name="fwland conventional">
    <channel name="throttle">
      <pure_gain name="throttle">
        <input>fcs/throttle-cmd-norm</input>
        <gain>1</gain>
        <clipto> <min>0</min> <max>1</max> </clipto>
        <output>fcs/throttle-pos-norm</output>
      </pure_gain>
    </channel>
    <!-- JSBSim fixes a component's step when the model loads, so the servo rate below is
         written per step: 6.667 x fwland/physics/dt-ratio (the current step / the step at
         load; fwland.sim.session sets it when the physics rate changes, docs/world.md) -->
    <property value="1">fwland/physics/dt-ratio</property>
    <channel name="surfaces">
      <pure_gain name="servo rate">
        <input>fwland/physics/dt-ratio</input>
        <gain>6.667</gain>
        <output>fwland/fcs/servo-rate-norm_s</output>
      </pure_gain>
      <!-- 200 deg/s over 30 deg travel = 6.667 per second (normalised) -->
      <actuator name="elevator actuator">
        <input>fcs/elevator-cmd-norm</input>
        <rate_limit>fwland/fcs/servo-rate-norm_s</rate_limit>
        <clipto> <min>-1</min> <max>1</max> </clipto>
        <output>fcs/elevator-pos-norm</output>
      </actuator>
      <pure_gain name="elevator rad">
        <input>fcs/elevator-pos-norm</input>
        <gain>0.523599</gain>
        <output>fcs/elevator-pos-rad</output>
      </pure_gain>
      <actuator name="aileron actuator">
        <input>fcs/aileron-cmd-norm</input>
        <rate_limit>fwland/fcs/servo-rate-norm_s</rate_limit>
        <clipto> <min>-1</min> <max>1</max> </clipto>
        <output>fcs/aileron-pos-norm</output>
      </actuator>
      <pure_gain name="aileron rad">
        <input>fcs/aileron-pos-norm</input>
        <gain>0.523599</gain>
        <output>fcs/aileron-pos-rad</output>
      </pure_gain>
      <actuator name="rudder actuator">
        <input>fcs/rudder-cmd-norm</input>
        <rate_limit>fwland/fcs/servo-rate-norm_s</rate_limit>
        <clipto> <min>-1</min> <max>1</max> </clipto>
        <output>fcs/rudder-pos-norm</output>
      </actuator>
      <pure_gain name="rudder rad">
        <input>fcs/rudder-pos-norm</input>
        <gain>0.523599</gain>
        <output>fcs/rudder-pos-rad</output>
      </pure_gain>
    </channel>
  </flight_control>

  <!-- mean wind at the CG height and the turbulence fade, every physics step (docs/world.md) -->
  <system file="../systems/fwland_world"/>

  <system name="fwland contact loads">
    <!-- Normal load of each contact in N: max(0, k * compression + b * compression speed) while
         WOW, the same law FGLGear uses for a linear spring/damper. -->
    <channel name="loads">
      <fcs_function name="load nose_wheel"><function><product><property>gear/unit[0]/WOW</property><max><value>0</value><sum>
        <product><value>914.4</value><property>gear/unit[0]/compression-ft</property></product>
        <product><value>24.384</value><property>gear/unit[0]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-nose_wheel-n</output></fcs_function>
      <fcs_function name="load left_main_wheel"><function><product><property>gear/unit[1]/WOW</property><max><value>0</value><sum>
        <product><value>1524.0</value><property>gear/unit[1]/compression-ft</property></product>
        <product><value>36.576</value><property>gear/unit[1]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-left_main_wheel-n</output></fcs_function>
      <fcs_function name="load right_main_wheel"><function><product><property>gear/unit[2]/WOW</property><max><value>0</value><sum>
        <product><value>1524.0</value><property>gear/unit[2]/compression-ft</property></product>
        <product><value>36.576</value><property>gear/unit[2]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-right_main_wheel-n</output></fcs_function>
      <fcs_function name="load tail"><function><product><property>contact/unit[3]/WOW</property><max><value>0</value><sum>
        <product><value>1219.2</value><property>contact/unit[3]/compression-ft</property></product>
        <product><value>30.48</value><property>contact/unit[3]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-tail-n</output></fcs_function>
      <fcs_function name="load left_wingtip"><function><product><property>contact/unit[4]/WOW</property><max><value>0</value><sum>
        <product><value>1219.2</value><property>contact/unit[4]/compression-ft</property></product>
        <product><value>30.48</value><property>contact/unit[4]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-left_wingtip-n</output></fcs_function>
      <fcs_function name="load right_wingtip"><function><product><property>contact/unit[5]/WOW</property><max><value>0</value><sum>
        <product><value>1219.2</value><property>contact/unit[5]/compression-ft</property></product>
        <product><value>30.48</value><property>contact/unit[5]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-right_wingtip-n</output></fcs_function>
      <fcs_function name="load belly"><function><product><property>contact/unit[6]/WOW</property><max><value>0</value><sum>
        <product><value>1219.2</value><property>contact/unit[6]/compression-ft</property></product>
        <product><value>30.48</value><property>contact/unit[6]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-belly-n</output></fcs_function>
    </channel>
  </system>

  <aerodynamics>
    <!-- Stall blend, Beard & McLain eq. 4.10, a0 = 0.2443 rad (14 deg), M = 50: C_L peaks at 11.3 deg -->
    <function name="aero/fwland/sigma">
      <description>stall blend weight: 0 attached flow, 1 flat plate</description>
      <quotient>
        <sum>
          <value>1</value>
          <exp><product><value>-50</value><difference><property>aero/alpha-rad</property><value>0.2443</value></difference></product></exp>
          <exp><product><value>50</value><sum><property>aero/alpha-rad</property><value>0.2443</value></sum></product></exp>
        </sum>
        <product>
          <sum><value>1</value><exp><product><value>-50</value><difference><property>aero/alpha-rad</property><value>0.2443</value></difference></product></exp></sum>
          <sum><value>1</value><exp><product><value>50</value><sum><property>aero/alpha-rad</property><value>0.2443</value></sum></product></exp></sum>
        </product>
      </quotient>
    </function>
    <function name="aero/fwland/CL-linear">
      <description>attached-flow lift C_L0 + C_La a</description>
      <sum><value>0.23</value><product><value>5.61</value><property>aero/alpha-rad</property></product></sum>
    </function>
    <function name="aero/fwland/CL-post-stall">
      <description>post-stall lift, Viterna and Corrigan (1982): A1 sin 2a + A2 cos^2 a / sin a
        (sin a floored at 0.05 in magnitude), A1 = C_Dmax / 2, C_Dmax = 1.11 + 0.018 AR = 1.3844,
        A2 matched to 0.8 x the attached-flow C_L max at a0: a plateau, not a flat plate</description>
      <sum>
        <product><value>0.6922</value><sin><product><value>2</value><property>aero/alpha-rad</property></product></sin></product>
        <product>
          <value>0.1687</value>
          <cos><property>aero/alpha-rad</property></cos><cos><property>aero/alpha-rad</property></cos>
          <sin><property>aero/alpha-rad</property></sin>
          <quotient>
            <value>1</value>
            <max>
              <product><sin><property>aero/alpha-rad</property></sin><sin><property>aero/alpha-rad</property></sin></product>
              <value>0.0025</value>
            </max>
          </quotient>
        </product>
      </sum>
    </function>
    <function name="aero/fwland/CL-static">
      <description>C_L(alpha) = (1-sigma)(C_L0 + C_La a) + sigma C_L,post-stall(a)</description>
      <sum>
        <product>
          <difference><value>1</value><property>aero/fwland/sigma</property></difference>
          <property>aero/fwland/CL-linear</property>
        </product>
        <product>
          <property>aero/fwland/sigma</property><property>aero/fwland/CL-post-stall</property>
        </product>
      </sum>
    </function>
    <!-- Ground effect (docs/airframes.md), switched by fwland/aero/ground-effect (1 on, 0 off):
         induced drag times phi = (16 h/b)^2 / (1 + (16 h/b)^2) (McCormick, "Aerodynamics,
         Aeronautics and Flight Mechanics", 1995), lift times the ratio of Helmbold lift slopes
         a(A/phi) / a(A), a(A) = A / (2 + sqrt(A^2 + 4)), A = 15.24; h = CG height. -->
    <property value="1">fwland/aero/ground-effect</property>
    <function name="aero/fwland/ge-phi-table">
      <description>phi(h/b) = (16 h/b)^2 / (1 + (16 h/b)^2), tabulated (clamped beyond the ends)</description>
      <table>
        <independentVar>aero/h_b-cg-ft</independentVar>
        <tableData>
            0.0    0.0000
            0.01   0.0250
            0.02   0.0929
            0.03   0.1873
            0.04   0.2906
            0.05   0.3902
            0.06   0.4796
            0.08   0.6210
            0.1    0.7191
            0.125  0.8000
            0.15   0.8521
            0.2    0.9110
            0.25   0.9412
            0.3    0.9584
            0.4    0.9762
            0.5    0.9846
            0.75   0.9931
            1.0    0.9961
        </tableData>
      </table>
    </function>
    <function name="aero/fwland/ge-phi">
      <description>induced-drag factor in ground effect (1 when switched off)</description>
      <sum>
        <value>1</value>
        <product>
          <property>fwland/aero/ground-effect</property>
          <difference><property>aero/fwland/ge-phi-table</property><value>1</value></difference>
        </product>
      </sum>
    </function>
    <function name="aero/fwland/ge-lift">
      <description>lift factor in ground effect: Helmbold slope a(A/max(phi, 0.05)) / a(A), tabulated</description>
      <sum>
        <value>1</value>
        <product>
          <property>fwland/aero/ground-effect</property>
          <difference>
            <table>
              <independentVar>aero/h_b-cg-ft</independentVar>
              <tableData>
            0.0    1.1323
            0.01   1.1323
            0.02   1.1260
            0.03   1.1121
            0.04   1.0971
            0.05   1.0829
            0.06   1.0703
            0.08   1.0507
            0.1    1.0373
            0.125  1.0264
            0.15   1.0195
            0.2    1.0116
            0.25   1.0077
            0.3    1.0054
            0.4    1.0031
            0.5    1.0020
            0.75   1.0009
            1.0    1.0005
              </tableData>
            </table>
            <value>1</value>
          </difference>
        </product>
      </sum>
    </function>
    <function name="aero/fwland/CL">
      <description>C_L = C_L(alpha) k_ge + C_Lq q c/2V + C_Lde de</description>
      <sum>
        <product><property>aero/fwland/CL-static</property><property>aero/fwland/ge-lift</property></product>
        <product><value>7.95</value><property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property></product>
        <product><value>0.13</value><property>fcs/elevator-pos-rad</property></product>
      </sum>
    </function>
    <function name="aero/fwland/CD">
      <description>C_D = C_Dp + (C_L0 + C_La a)^2/(pi e AR) + C_Dde |de| + sigma C_Dmax sin^2 a, pi e AR = 43.10</description>
      <sum>
        <value>0.043</value>
        <quotient>
          <product><property>aero/fwland/CL-linear</property><property>aero/fwland/CL-linear</property><property>aero/fwland/ge-phi</property></product>
          <value>43.10</value>
        </quotient>
        <product><value>0.0135</value><abs><property>fcs/elevator-pos-rad</property></abs></product>
        <product>
          <property>aero/fwland/sigma</property><value>1.3844</value>
          <sin><property>aero/alpha-rad</property></sin>
          <sin><property>aero/alpha-rad</property></sin>
        </product>
      </sum>
    </function>

    <axis name="X">
      <function name="aero/force/X">
        <description>qS(-C_D cos a + C_L sin a), stability to body axes</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <sum>
            <product><value>-1</value><property>aero/fwland/CD</property><cos><property>aero/alpha-rad</property></cos></product>
            <product><property>aero/fwland/CL</property><sin><property>aero/alpha-rad</property></sin></product>
          </sum>
        </product>
      </function>
    </axis>
    <axis name="Z">
      <function name="aero/force/Z">
        <description>qS(-C_D sin a - C_L cos a), stability to body axes</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <sum>
            <product><value>-1</value><property>aero/fwland/CD</property><sin><property>aero/alpha-rad</property></sin></product>
            <product><value>-1</value><property>aero/fwland/CL</property><cos><property>aero/alpha-rad</property></cos></product>
          </sum>
        </product>
      </function>
    </axis>
    <axis name="Y">
      <function name="aero/force/Y">
        <description>qS(C_Yb b + C_Yda da + C_Ydr dr)</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <sum>
            <product><value>-0.98</value><property>aero/beta-rad</property></product>
            <product><value>0.075</value><property>fcs/aileron-pos-rad</property></product>
            <product><value>0.19</value><property>fcs/rudder-pos-rad</property></product>
          </sum>
        </product>
      </function>
    </axis>
    <axis name="ROLL">
      <function name="aero/moment/roll">
        <description>qSb(C_lb b + C_lp p b/2V + C_lr r b/2V + C_lda da + C_ldr dr)</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property>
          <sum>
            <product><value>-0.13</value><property>aero/beta-rad</property></product>
            <product><value>-0.51</value><property>aero/bi2vel</property><property>velocities/p-aero-rad_sec</property></product>
            <product><value>0.25</value><property>aero/bi2vel</property><property>velocities/r-aero-rad_sec</property></product>
            <product><value>0.17</value><property>fcs/aileron-pos-rad</property></product>
            <product><value>0.0024</value><property>fcs/rudder-pos-rad</property></product>
          </sum>
        </product>
      </function>
    </axis>
    <axis name="PITCH">
      <function name="aero/moment/pitch">
        <description>qSc(C_m0 + C_ma a + C_mq q c/2V + C_mde de)</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/cbarw-ft</property>
          <sum>
            <value>0.0135</value>
            <product><value>-2.74</value><property>aero/alpha-rad</property></product>
            <product><value>-38.21</value><property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property></product>
            <product><value>-0.99</value><property>fcs/elevator-pos-rad</property></product>
          </sum>
        </product>
      </function>
    </axis>
    <axis name="YAW">
      <function name="aero/moment/yaw">
        <description>qSb(C_nb b + C_np p b/2V + C_nr r b/2V + C_nda da + C_ndr dr)</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property>
          <sum>
            <product><value>0.073</value><property>aero/beta-rad</property></product>
            <product><value>-0.069</value><property>aero/bi2vel</property><property>velocities/p-aero-rad_sec</property></product>
            <product><value>-0.095</value><property>aero/bi2vel</property><property>velocities/r-aero-rad_sec</property></product>
            <product><value>-0.011</value><property>fcs/aileron-pos-rad</property></product>
            <product><value>-0.069</value><property>fcs/rudder-pos-rad</property></product>
          </sum>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
