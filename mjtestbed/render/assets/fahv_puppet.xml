<!-- Kinematic puppet of the flexible air-breathing hypersonic vehicle (FAHV; Bolender-Doman / Parker
     waverider class) for rendering only: nothing here is simulated. Body axes x forward, y left, z up; metres;
     origin near the c.g. The pose comes from the analytic plant (FahvPlant.pose(), scaled by the render view).
     Shape (assumed, recognisable rather than exact; the model is per unit span and defines no planform):
     length 30.5 m (100 ft), forebody 14.3 m with 3 deg upper and 6.2 deg lower ramps, aftbody 16.2 m,
     scramjet nacelle under the body, elevator at the tail and canard near the nose on hinge joints.
     Hinge signs: positive joint angle = trailing edge down for both surfaces (delta_e > 0, delta_c > 0). -->
<mujoco model="fahv">
  <compiler angle="radian" inertiafromgeom="false"/>
  <default>
    <geom contype="0" conaffinity="0" mass="0" rgba="0.18 0.19 0.22 1"/>
    <joint type="hinge" limited="false" damping="0"/>
  </default>
  <asset>
    <mesh name="forebody" inertia="shell" vertex="
       14.3 0 0    14.3 0.25 -0.05   14.3 -0.25 -0.05
       0 3.0 0.75  0 -3.0 0.75       0 3.0 -1.56   0 -3.0 -1.56"/>
    <mesh name="aftbody" inertia="shell" vertex="
       0 3.0 0.75  0 -3.0 0.75   0 3.0 -1.56   0 -3.0 -1.56
       -16.2 2.6 0.35  -16.2 -2.6 0.35  -16.2 2.6 -0.2  -16.2 -2.6 -0.2"/>
    <mesh name="nacelle" inertia="shell" vertex="
       1.5 1.4 -1.45  1.5 -1.4 -1.45  -1.0 1.4 -2.35  -1.0 -1.4 -2.35
       -9.0 1.4 -1.9  -9.0 -1.4 -1.9  -9.0 1.4 -2.35  -9.0 -1.4 -2.35"/>
    <mesh name="fin" inertia="shell" vertex="
       -10.0 0.06 0.55  -10.0 -0.06 0.55  -15.8 0.06 0.4  -15.8 -0.06 0.4
       -15.8 0.06 4.2   -15.8 -0.06 4.2   -14.0 0.03 4.2  -14.0 -0.03 4.2"/>
  </asset>
  <worldbody>
    <body name="fahv">
      <joint name="root" type="free"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <geom name="forebody" type="mesh" mesh="forebody" rgba="0.22 0.23 0.26 1"/>
      <geom name="aftbody" type="mesh" mesh="aftbody" rgba="0.16 0.17 0.2 1"/>
      <geom name="nacelle" type="mesh" mesh="nacelle" rgba="0.45 0.45 0.48 1"/>
      <geom name="fin" type="mesh" mesh="fin" rgba="0.7 0.7 0.72 1"/>
      <geom name="nose_cap" type="sphere" size="0.12" pos="14.3 0 -0.02" rgba="0.9 0.35 0.1 1"/>
      <camera name="chase" mode="trackcom" pos="-38 -30 14" xyaxes="0.6196 -0.7849 0 0.218 0.1721 0.9606"/>
      <camera name="side" mode="trackcom" pos="0 -60 2" xyaxes="1 0 0 0 0 1"/>
      <body name="elevator_left" pos="-16.2 1.6 -0.05">
        <joint name="elevator_left" axis="0 -1 0"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01"/>
        <geom name="elevator_left" type="box" size="1.1 1.1 0.06" pos="-1.1 0 0" rgba="0.85 0.3 0.15 1"/>
      </body>
      <body name="elevator_right" pos="-16.2 -1.6 -0.05">
        <joint name="elevator_right" axis="0 -1 0"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01"/>
        <geom name="elevator_right" type="box" size="1.1 1.1 0.06" pos="-1.1 0 0" rgba="0.85 0.3 0.15 1"/>
      </body>
      <body name="canard_left" pos="8.5 1.7 0.2">
        <joint name="canard_left" axis="0 -1 0"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01"/>
        <geom name="canard_left" type="box" size="0.7 1.3 0.05" pos="-0.7 0.9 0" rgba="0.15 0.45 0.85 1"/>
      </body>
      <body name="canard_right" pos="8.5 -1.7 0.2">
        <joint name="canard_right" axis="0 -1 0"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01"/>
        <geom name="canard_right" type="box" size="0.7 1.3 0.05" pos="-0.7 -0.9 0" rgba="0.15 0.45 0.85 1"/>
      </body>
    </body>
  </worldbody>
</mujoco>
