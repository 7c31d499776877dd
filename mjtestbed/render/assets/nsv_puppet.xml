<!-- Kinematic puppet of the near-space vehicle (NASA winged-cone, TM-102610; reference/nsv_parameters.md) for
     rendering only: nothing here is simulated. Body axes x forward, y left, z up; metres; origin at the c.g.
     Dimensions from TM Table I where the sheet gives them: fuselage 60.96 m (200 ft), cone half-angle 5 deg,
     cylinder radius 3.92 m (12.87 ft), span 18.29 m (60 ft), elevons between span stations 4.57 and 8.47 m
     (15.0 and 27.78 ft) with 2.2 m (7.22 ft) chord, vertical tail span 9.9 m (32.48 ft) with 70 deg leading-edge
     sweep, full-span rudder hinged at 25 % of the tail chord. The rest (wing sweep, engine nozzle) is assumed.
     Hinge signs follow the plant (TM p. 6): positive elevon = trailing edge up (delta_a right, delta_e left);
     positive rudder = trailing edge left. -->
<mujoco model="nsv">
  <compiler angle="radian" inertiafromgeom="false"/>
  <default>
    <geom contype="0" conaffinity="0" mass="0" rgba="0.86 0.87 0.9 1"/>
    <joint type="hinge" limited="false" damping="0"/>
  </default>
  <asset>
    <mesh name="cone" inertia="shell" vertex="
       36 0 0
       -8 3.92 0  -8 2.77 2.77  -8 0 3.92  -8 -2.77 2.77  -8 -3.92 0  -8 -2.77 -2.77  -8 0 -3.92  -8 2.77 -2.77"/>
    <mesh name="wing_left" inertia="shell" vertex="
       -4 3.3 0.12  -4 3.3 -0.12  -22.8 3.3 0.12  -22.8 3.3 -0.12  -22.8 9.14 0.04  -22.8 9.14 -0.04"/>
    <mesh name="wing_right" inertia="shell" vertex="
       -4 -3.3 0.12  -4 -3.3 -0.12  -22.8 -3.3 0.12  -22.8 -3.3 -0.12  -22.8 -9.14 0.04  -22.8 -9.14 -0.04"/>
    <mesh name="tail" inertia="shell" vertex="
       -13.0 0.1 3.7  -13.0 -0.1 3.7  -21.5 0.1 3.7  -21.5 -0.1 3.7
       -21.5 0.05 13.6  -21.5 -0.05 13.6  -16.6 0.05 13.6  -16.6 -0.05 13.6"/>
  </asset>
  <worldbody>
    <body name="nsv">
      <joint name="root" type="free"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <geom name="cone" type="mesh" mesh="cone"/>
      <geom name="cylinder" type="cylinder" size="3.92 6" pos="-14 0 0" euler="0 1.5707963 0"/>
      <geom name="nozzle" type="cylinder" size="2.9 2.5" pos="-22.5 0 0" euler="0 1.5707963 0"
            rgba="0.3 0.3 0.32 1"/>
      <geom name="nose_tip" type="sphere" size="0.25" pos="35.8 0 0" rgba="0.1 0.1 0.1 1"/>
      <geom name="wing_left" type="mesh" mesh="wing_left" rgba="0.45 0.47 0.52 1"/>
      <geom name="wing_right" type="mesh" mesh="wing_right" rgba="0.45 0.47 0.52 1"/>
      <geom name="tail" type="mesh" mesh="tail" rgba="0.75 0.76 0.8 1"/>
      <camera name="chase" mode="trackcom" pos="-95 -70 38" xyaxes="0.6139 -0.7894 0 0.2496 0.1941 0.9487"/>
      <camera name="side" mode="trackcom" pos="0 -120 5" xyaxes="1 0 0 0 0 1"/>
      <body name="elevon_left" pos="-22.8 6.52 0">
        <joint name="elevon_left" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01"/>
        <geom name="elevon_left" type="box" size="1.1 1.95 0.07" pos="-1.1 0 0" rgba="0.85 0.3 0.15 1"/>
      </body>
      <body name="elevon_right" pos="-22.8 -6.52 0">
        <joint name="elevon_right" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01"/>
        <geom name="elevon_right" type="box" size="1.1 1.95 0.07" pos="-1.1 0 0" rgba="0.15 0.45 0.85 1"/>
      </body>
      <body name="rudder" pos="-20.1 0 8.65">
        <joint name="rudder" axis="0 0 -1"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01"/>
        <geom name="rudder" type="box" size="0.75 0.08 4.6" pos="-0.75 0 0" rgba="0.85 0.75 0.15 1"/>
      </body>
    </body>
  </worldbody>
</mujoco>
