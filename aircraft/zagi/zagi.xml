<?xml version="1.0"?>
<!--
  fwland JSBSim model: Zagi, 1.42 m flying wing, hand launch, belly landing.

  SOURCES
  - R. W. Beard and T. W. McLain, "Small Unmanned Aircraft: Theory and Practice", Princeton 2012,
    Appendix E, Table E.1 (Zagi flying wing), and ch. 4 for the model structure (linear
    coefficients, stall blend eq. 4.10, drag polar eq. 4.11, rate terms p b/2V, q c/2V).
    The authors warn that these numbers have issues; the model is tuned only where stated below.
  - Mass and inertia as Table E.1: m 1.56 kg, Jx 0.1147, Jy 0.0576, Jz 0.1712, Jxz 0.0015 kg m^2.

  ASSUMPTIONS (every one, with the reason)
  - Stall: blend midpoint a0 = 0.2618 rad (15 deg), M = 50. With Beard's blend the lift peaks about
    2.6 deg before a0: C_L max = 0.78 at alpha = 12.4 deg, which is the stall angle docs/airframes.md asks
    for ("a0 about 10-12 deg, C_L max about 0.8-0.9"; with M = 50 a midpoint of 10-12 deg would
    give C_L max 0.53-0.61 and a stall speed of 12.6-13.5 m/s, outside the published 10-11 m/s of docs/airframes.md).
    Predicted 1 g stall speed at 1.56 kg, sea level: 11.1 m/s. The published a0 = 27 deg is not used.
    Post-stall lift: a plateau (Viterna and Corrigan
    1982, C_L = A1 sin 2a + A2 cos^2 a / sin a, A1 = C_Dmax/2, C_Dmax = 1.11 + 0.018 AR, A2 so that
    it is 0.8 x the attached-flow C_L max at a0; docs/airframes.md), not Beard's flat plate 2 sign(a)
    sin^2 a cos a, which lost 73 % of the lift between 12.7 and 20 deg. fwland also adds
    sigma * C_Dmax sin^2 a to the drag (post-stall drag). Ground effect on induced drag and lift
    (McCormick phi, Helmbold slope; switch fwland/aero/ground-effect, on).
  - Drag: Beard's polar C_D = C_Dp + (C_L0 + C_La a)^2 / (pi e AR), C_Dp 0.0254, e 0.9,
    AR = b^2/S = 7.81, instead of the linear C_D0 + C_Da a (0.01631, 0.2108), which turns negative
    below a = -4.4 deg. Elevon drag: the published C_Dde = 0.3045 is used as the coefficient of
    de^2 (per rad^2), not of |de|: 0.3045 |de| at the published trim (-16 deg of elevon at 15 m/s)
    would triple the cruise drag (trim throttle > 0.9).
    C_Dq, C_Db not published: 0.
  - Pitch: C_m0 = +0.02 instead of the published -0.02338. With the published value the elevons
    need -16 deg at 15 m/s cruise and -20 deg at a 13 m/s approach, which leaves only about 10 deg
    for roll in the +-30 deg elevon mix (and a flare would saturate them); a reflexed flying
    wing trims near neutral elevon. With +0.02: about -6 deg at cruise, -18 deg at C_L max.
    C_ma, C_mq, C_mde as published.
  - Side force: only C_Yb -0.07359 is published (C_Yp, C_Yr, C_Yda = 0).
  - Yaw: C_nb = -0.00040 is published (slightly unstable); fwland adds +0.010 for the two
    winglets the real Zagi carries (assumed), giving C_nb = +0.0096 (weakly stable, no yaw drift).
    The lateral modes stay lightly damped (no fin, C_nr = -0.00434 as published): a 3 deg aileron
    doublet leaves a +-3 deg sideslip oscillation of about 4 s period that decays slowly; a
    larger C_nr (-0.024) changed that little, so the published value is kept.
  - Lift and drag are resolved in the stability axes (rotation by alpha only, as Beard eq. 4.19):
    X = qS(-C_D cos a + C_L sin a), Z = qS(-C_D sin a - C_L cos a); side force and moments are body
    axes. Aerodynamic reference point = CG (the coefficients are about the CG).
  - Elevons: +-30 deg, 200 deg/s (assumed, like the X8), mixing de = (dr + dl)/2,
    da = (dl - dr)/2, i.e. dl = de + da, dr = de - da, each clipped to +-30 deg. Positive de =
    trailing edges down (C_L_de > 0, C_m_de < 0), positive da = roll right (C_l_da > 0).
  - Propulsion: engine/zagi_motor.xml (1200 KV, 3S) + engine/zagi_prop.xml (8 in, Beard's
    propeller curves) for about 8 N static (docs/airframes.md). Pusher at the trailing edge, thrust line
    through the CG. Brushless motor: no zero-rpm spike.
  - Geometry (structural frame: x aft, y right, z up, origin at the CG), estimates from photos:
    nose (-0.22, 0, -0.04), left/right belly points (0.04, -+0.08, -0.045), tail = trailing-edge
    centre (0.25, 0, -0.005), swept wingtips (0.30, -+0.71, 0.0). At rest it sits about level
    (-1 deg) on nose + belly points; in a belly touchdown the tail strikes first above about
    +10 deg pitch, the nose below about -1 deg.
  - Contacts are STRUCTURE with explicit spring 700 N/m and damping 20 N s/m each (EPP foam on
    grass, damping ratio about 0.5, about 7 mm static compression; touchdown peaks 5-7 g at
    1.5 m/s sink).
    Friction as written: static 0.5, sliding 0.35 (docs/airframes.md foam on short dry grass).

  MEASURED (jsbsim 1.3.3, dt 1/400 s, sea level; tests/integration/test_aircraft.py)
  - Static thrust 8.45 N at full throttle. Level trim at 15 m/s: throttle 0.66, alpha 6.0 deg,
    elevator cmd -0.24; at 13 m/s: throttle 0.59, alpha 8.8 deg, elevator -0.39.
  - Idle slow-down stall (C_L max) at 10.89 m/s (published about 10-11 m/s; C_L max 0.85 with
    the post-stall plateau, 11.4 m/s with the flat plate).
  - Belly slide from 12 m/s: 28.8 m at mu 0.25 (V^2/2 mu g = 29.4 m), 20.9 m at mu 0.35.
  - Nominal hand launch (release at 1.33 x stall, +10 deg, launch detection on): 15 m height
    5.3 s after release.
  - JSBSim step: stable at 1/100 s and finer (1/50 s chatters); use 1/400 s.
    Bare run(): ~1.3-1.6e5 steps/s.

  PER-RUN FRICTION (what the simulator writes, verified on jsbsim 1.3.3)
  - Each contact exposes read-write contact/unit[i]/static_friction_coeff and
    contact/unit[i]/dynamic_friction_coeff (i = 0..5 in the order below); writing them after
    load_model/run_ic changes the friction from the next step (run_ic does not reset them).
    JSBSim's STRUCTURE contact uses the dynamic coefficient while the contact point moves
    (> 1e-3 ft/s) and the static one when it sticks. Alternatively ground/static-friction-factor
    scales both for all contacts.

  PROPERTIES FOR THE SIMULATOR / AUTOPILOT
  - fcs/throttle-cmd-norm (0..1), fcs/elevator-cmd-norm (-1..1, +1 = nose down),
    fcs/aileron-cmd-norm (-1..1, +1 = roll right). Positions: fcs/elevon-left-pos-rad,
    fcs/elevon-right-pos-rad, fcs/elevator-pos-rad, fcs/aileron-pos-rad.
  - Contacts, index i in this order: 0 nose, 1 left_belly, 2 right_belly, 3 tail,
    4 left_wingtip, 5 right_wingtip (all STRUCTURE, so contact/unit[i], not gear/unit[i]).
    contact/unit[i]/WOW, contact/unit[i]/AGL-ft, contact/unit[i]/compression-ft;
    fwland/load-<name>-n (normal load in N, computed below from spring and damping).
  - Hand launch (docs/airframes.md): external_reactions/hold/magnitude (lbf, LOCAL frame, direction
    external_reactions/hold/x|y|z, default 0 0 -1 = up, at the CG) and
    external_reactions/throw/magnitude (lbf, BODY frame, direction external_reactions/throw/x|y|z,
    default 1 0 0 = forward along the body x axis, at the CG). Release: zero both.
    external_reactions/hold-moment/magnitude-lbsft (lbf ft, BODY frame, axis
    external_reactions/hold-moment/l|m|n, default 1 0 0): an optional torque for the hand.
-->
<fdm_config name="zagi" version="2.0" release="ALPHA"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author>fwland</author>
    <description>Zagi flying wing (Beard and McLain 2012, Appendix E)</description>
    <reference refID="Beard2012" author="Beard and McLain" title="Small Unmanned Aircraft: Theory and Practice" date="2012"/>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> 0.2589 </wingarea>
    <wingspan unit="M"> 1.4224 </wingspan>
    <chord unit="M"> 0.3302 </chord>
    <location name="AERORP" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
    <location name="EYEPOINT" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
    <location name="VRP" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
  </metrics>

  <!-- negated_crossproduct_inertia="false": ixz is Beard's Jxz as is (docs/airframes.md), verified by the
       roll/yaw coupling test: a pure roll moment gives r_dot / p_dot = Jxz / Jz > 0. -->
  <mass_balance negated_crossproduct_inertia="false">
    <ixx unit="KG*M2"> 0.1147 </ixx>
    <iyy unit="KG*M2"> 0.0576 </iyy>
    <izz unit="KG*M2"> 0.1712 </izz>
    <ixy unit="KG*M2"> 0 </ixy>
    <ixz unit="KG*M2"> 0.0015 </ixz>
    <iyz unit="KG*M2"> 0 </iyz>
    <emptywt unit="KG"> 1.56 </emptywt>
    <location name="CG" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
  </mass_balance>

  <ground_reactions>
    <contact type="STRUCTURE" name="nose">
      <location unit="M"> <x>-0.22</x> <y>0</y> <z>-0.04</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 700 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 20 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="left_belly">
      <location unit="M"> <x>0.04</x> <y>-0.08</y> <z>-0.045</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 700 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 20 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="right_belly">
      <location unit="M"> <x>0.04</x> <y>0.08</y> <z>-0.045</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 700 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 20 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="tail">
      <location unit="M"> <x>0.25</x> <y>0</y> <z>-0.005</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 700 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 20 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="left_wingtip">
      <location unit="M"> <x>0.3</x> <y>-0.71</y> <z>0.0</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 700 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 20 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="right_wingtip">
      <location unit="M"> <x>0.3</x> <y>0.71</y> <z>0.0</z> </location>
      <static_friction> 0.5 </static_friction>
      <dynamic_friction> 0.35 </dynamic_friction>
      <spring_coeff unit="N/M"> 700 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 20 </damping_coeff>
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
    <engine file="zagi_motor">
      <thruster file="zagi_prop">
        <location unit="M"> <x>0.27</x> <y>0</y> <z>0</z> </location>
        <orient unit="DEG"> <roll>0</roll> <pitch>0</pitch> <yaw>0</yaw> </orient>
        <sense> 1 </sense>
      </thruster>
    </engine>
  </propulsion>

  <flight_control name="fwland elevons">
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
    <channel name="elevons">
      <pure_gain name="servo rate">
        <input>fwland/physics/dt-ratio</input>
        <gain>6.667</gain>
        <output>fwland/fcs/servo-rate-norm_s</output>
      </pure_gain>
      <summer name="elevon left cmd">
        <input>fcs/elevator-cmd-norm</input>
        <input>fcs/aileron-cmd-norm</input>
        <clipto> <min>-1</min> <max>1</max> </clipto>
        <output>fcs/elevon-left-cmd-norm</output>
      </summer>
      <summer name="elevon right cmd">
        <input>fcs/elevator-cmd-norm</input>
        <input>-fcs/aileron-cmd-norm</input>
        <clipto> <min>-1</min> <max>1</max> </clipto>
        <output>fcs/elevon-right-cmd-norm</output>
      </summer>
      <!-- 200 deg/s over 30 deg travel = 6.667 per second (normalised) -->
      <actuator name="elevon left actuator">
        <input>fcs/elevon-left-cmd-norm</input>
        <rate_limit>fwland/fcs/servo-rate-norm_s</rate_limit>
        <clipto> <min>-1</min> <max>1</max> </clipto>
        <output>fcs/elevon-left-pos-norm</output>
      </actuator>
      <actuator name="elevon right actuator">
        <input>fcs/elevon-right-cmd-norm</input>
        <rate_limit>fwland/fcs/servo-rate-norm_s</rate_limit>
        <clipto> <min>-1</min> <max>1</max> </clipto>
        <output>fcs/elevon-right-pos-norm</output>
      </actuator>
      <pure_gain name="elevon left rad">
        <input>fcs/elevon-left-pos-norm</input>
        <gain>0.523599</gain>
        <output>fcs/elevon-left-pos-rad</output>
      </pure_gain>
      <pure_gain name="elevon right rad">
        <input>fcs/elevon-right-pos-norm</input>
        <gain>0.523599</gain>
        <output>fcs/elevon-right-pos-rad</output>
      </pure_gain>
      <fcs_function name="elevator equivalent">
        <function>
          <product> <value>0.5</value>
            <sum> <property>fcs/elevon-left-pos-rad</property> <property>fcs/elevon-right-pos-rad</property> </sum>
          </product>
        </function>
        <output>fcs/elevator-pos-rad</output>
      </fcs_function>
      <fcs_function name="aileron equivalent">
        <function>
          <product> <value>0.5</value>
            <difference> <property>fcs/elevon-left-pos-rad</property> <property>fcs/elevon-right-pos-rad</property> </difference>
          </product>
        </function>
        <output>fcs/aileron-pos-rad</output>
      </fcs_function>
    </channel>
  </flight_control>

  <!-- mean wind at the CG height and the turbulence fade, every physics step (docs/world.md) -->
  <system file="../systems/fwland_world"/>

  <system name="fwland contact loads">
    <!-- Normal load of each contact in N: max(0, k * compression + b * compression speed) while
         WOW, the same law FGLGear uses for a linear spring/damper (k 700 N/m, b 20 N s/m). -->
    <channel name="loads">
      <fcs_function name="load nose"><function><product><property>contact/unit[0]/WOW</property><max><value>0</value><sum>
        <product><value>213.36</value><property>contact/unit[0]/compression-ft</property></product>
        <product><value>6.096</value><property>contact/unit[0]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-nose-n</output></fcs_function>
      <fcs_function name="load left_belly"><function><product><property>contact/unit[1]/WOW</property><max><value>0</value><sum>
        <product><value>213.36</value><property>contact/unit[1]/compression-ft</property></product>
        <product><value>6.096</value><property>contact/unit[1]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-left_belly-n</output></fcs_function>
      <fcs_function name="load right_belly"><function><product><property>contact/unit[2]/WOW</property><max><value>0</value><sum>
        <product><value>213.36</value><property>contact/unit[2]/compression-ft</property></product>
        <product><value>6.096</value><property>contact/unit[2]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-right_belly-n</output></fcs_function>
      <fcs_function name="load tail"><function><product><property>contact/unit[3]/WOW</property><max><value>0</value><sum>
        <product><value>213.36</value><property>contact/unit[3]/compression-ft</property></product>
        <product><value>6.096</value><property>contact/unit[3]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-tail-n</output></fcs_function>
      <fcs_function name="load left_wingtip"><function><product><property>contact/unit[4]/WOW</property><max><value>0</value><sum>
        <product><value>213.36</value><property>contact/unit[4]/compression-ft</property></product>
        <product><value>6.096</value><property>contact/unit[4]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-left_wingtip-n</output></fcs_function>
      <fcs_function name="load right_wingtip"><function><product><property>contact/unit[5]/WOW</property><max><value>0</value><sum>
        <product><value>213.36</value><property>contact/unit[5]/compression-ft</property></product>
        <product><value>6.096</value><property>contact/unit[5]/compression-velocity-fps</property></product>
      </sum></max></product></function><output>fwland/load-right_wingtip-n</output></fcs_function>
    </channel>
  </system>

  <aerodynamics>
    <!-- Stall blend, Beard & McLain eq. 4.10, a0 = 0.2618 rad (15 deg), M = 50: C_L peaks at 12.4 deg -->
    <function name="aero/fwland/sigma">
      <description>stall blend weight: 0 attached flow, 1 flat plate</description>
      <quotient>
        <sum>
          <value>1</value>
          <exp><product><value>-50</value><difference><property>aero/alpha-rad</property><value>0.2618</value></difference></product></exp>
          <exp><product><value>50</value><sum><property>aero/alpha-rad</property><value>0.2618</value></sum></product></exp>
        </sum>
        <product>
          <sum><value>1</value><exp><product><value>-50</value><difference><property>aero/alpha-rad</property><value>0.2618</value></difference></product></exp></sum>
          <sum><value>1</value><exp><product><value>50</value><sum><property>aero/alpha-rad</property><value>0.2618</value></sum></product></exp></sum>
        </product>
      </quotient>
    </function>
    <function name="aero/fwland/CL-linear">
      <description>attached-flow lift C_L0 + C_La a</description>
      <sum><value>0.09167</value><product><value>3.5016</value><property>aero/alpha-rad</property></product></sum>
    </function>
    <function name="aero/fwland/CL-post-stall">
      <description>post-stall lift, Viterna and Corrigan (1982): A1 sin 2a + A2 cos^2 a / sin a
        (sin a floored at 0.05 in magnitude), A1 = C_Dmax / 2, C_Dmax = 1.11 + 0.018 AR = 1.2507,
        A2 matched to 0.8 x the attached-flow C_L max at a0: a plateau, not a flat plate</description>
      <sum>
        <product><value>0.6253</value><sin><product><value>2</value><property>aero/alpha-rad</property></product></sin></product>
        <product>
          <value>0.086</value>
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
         a(A/phi) / a(A), a(A) = A / (2 + sqrt(A^2 + 4)), A = 7.81; h = CG height. -->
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
            0.0    1.2718
            0.01   1.2718
            0.02   1.2579
            0.03   1.2279
            0.04   1.1959
            0.05   1.1659
            0.06   1.1397
            0.08   1.0996
            0.1    1.0727
            0.125  1.0511
            0.15   1.0375
            0.2    1.0224
            0.25   1.0147
            0.3    1.0104
            0.4    1.0059
            0.5    1.0038
            0.75   1.0017
            1.0    1.0010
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
        <product><value>2.8932</value><property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property></product>
        <product><value>0.2724</value><property>fcs/elevator-pos-rad</property></product>
      </sum>
    </function>
    <function name="aero/fwland/CD">
      <description>C_D = C_Dp + (C_L0 + C_La a)^2/(pi e AR) + C_Dde de^2 + sigma C_Dmax sin^2 a, pi e AR = 22.08</description>
      <sum>
        <value>0.0254</value>
        <quotient>
          <product><property>aero/fwland/CL-linear</property><property>aero/fwland/CL-linear</property><property>aero/fwland/ge-phi</property></product>
          <value>22.08</value>
        </quotient>
        <product><value>0.3045</value><property>fcs/elevator-pos-rad</property><property>fcs/elevator-pos-rad</property></product>
        <product>
          <property>aero/fwland/sigma</property><value>1.2507</value>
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
        <description>qS C_Yb b</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
          <value>-0.07359</value><property>aero/beta-rad</property>
        </product>
      </function>
    </axis>
    <axis name="ROLL">
      <function name="aero/moment/roll">
        <description>qSb(C_lb b + C_lp p b/2V + C_lr r b/2V + C_lda da)</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property>
          <sum>
            <product><value>-0.02854</value><property>aero/beta-rad</property></product>
            <product><value>-0.3209</value><property>aero/bi2vel</property><property>velocities/p-aero-rad_sec</property></product>
            <product><value>0.03066</value><property>aero/bi2vel</property><property>velocities/r-aero-rad_sec</property></product>
            <product><value>0.1682</value><property>fcs/aileron-pos-rad</property></product>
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
            <value>0.02</value> <!-- published C_m0 = -0.02338, see header -->
            <product><value>-0.5675</value><property>aero/alpha-rad</property></product>
            <product><value>-1.3990</value><property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property></product>
            <product><value>-0.3254</value><property>fcs/elevator-pos-rad</property></product>
          </sum>
        </product>
      </function>
    </axis>
    <axis name="YAW">
      <function name="aero/moment/yaw">
        <description>qSb(C_nb b + C_np p b/2V + C_nr r b/2V + C_nda da), C_nb = -0.00040 + 0.010 (winglets)</description>
        <product>
          <property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property>
          <sum>
            <product><value>0.0096</value><property>aero/beta-rad</property></product>
            <product><value>-0.01297</value><property>aero/bi2vel</property><property>velocities/p-aero-rad_sec</property></product>
            <product><value>-0.00434</value><property>aero/bi2vel</property><property>velocities/r-aero-rad_sec</property></product>
            <product><value>-0.00328</value><property>fcs/aileron-pos-rad</property></product>
          </sum>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
