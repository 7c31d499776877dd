<!-- Quadrotor of Wang et al. (RIMNI 2026), Table 1: m = 2 kg, L = 0.325 m, Ix = Iy = 0.082, Iz = 0.149 kg m^2,
     drag coefficients a_i = 0.6 (N s/rad). "+" configuration: rotor 1 on +x (front), 2 on +y, 3 on -x, 4 on -y.
     Each rotor is a site motor along body z; its gear carries the yaw reaction torque k_tau = 0.0201 N m per N
     (assumed: the Skydio X2 value in MuJoCo Menagerie, reference/mujoco_notes.md 9.1), with rotors 1 and 3 (diagonally
     opposite) sharing a sign. No air density or viscosity: the paper's drag is linear and is given by the free joint's
     per-dof damping (RK4: fourth order like the analytic twin), set from QuadrotorParams by the plant (translational dofs: world-frame a_x, a_y, a_z; rotational
     dofs: body-frame a_i L). Geoms are visual only (no mass, no contacts). -->
<mujoco model="quadrotor">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" gravity="0 0 -9.8" density="0" viscosity="0" integrator="RK4">
    <!-- No geom collides and no joint is limited or constrained: the collision and constraint stages are skipped,
         with the same results bit for bit and about 15 % less time per step. Enable both again to add contacts. -->
    <flag contact="disable" constraint="disable"/>
  </option>
  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <default>
    <geom contype="0" conaffinity="0" mass="0"/>
    <site size="0.01"/>
  </default>
  <worldbody>
    <body name="quadrotor" pos="0 0 0">
      <joint name="root" type="free" damping="0.6"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.082 0.082 0.149"/>
      <geom name="hub" type="box" size="0.06 0.06 0.025" rgba="0.15 0.15 0.18 1"/>
      <geom name="arm_x" type="capsule" fromto="-0.325 0 0 0.325 0 0" size="0.012" rgba="0.3 0.3 0.33 1"/>
      <geom name="arm_y" type="capsule" fromto="0 -0.325 0 0 0.325 0" size="0.012" rgba="0.3 0.3 0.33 1"/>
      <geom name="rotor1" type="cylinder" pos="0.325 0 0.02" size="0.11 0.004" rgba="0.9 0.25 0.2 0.7"/>
      <geom name="rotor2" type="cylinder" pos="0 0.325 0.02" size="0.11 0.004" rgba="0.2 0.6 0.9 0.7"/>
      <geom name="rotor3" type="cylinder" pos="-0.325 0 0.02" size="0.11 0.004" rgba="0.2 0.6 0.9 0.7"/>
      <geom name="rotor4" type="cylinder" pos="0 -0.325 0.02" size="0.11 0.004" rgba="0.2 0.6 0.9 0.7"/>
      <site name="rotor1" pos="0.325 0 0"/>
      <site name="rotor2" pos="0 0.325 0"/>
      <site name="rotor3" pos="-0.325 0 0"/>
      <site name="rotor4" pos="0 -0.325 0"/>
      <camera name="track" mode="trackcom" pos="-3.5 -3.5 2.5" xyaxes="1 -1 0 0.35 0.35 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="thrust1" site="rotor1" gear="0 0 1 0 0 -0.0201"/>
    <motor name="thrust2" site="rotor2" gear="0 0 1 0 0 0.0201"/>
    <motor name="thrust3" site="rotor3" gear="0 0 1 0 0 -0.0201"/>
    <motor name="thrust4" site="rotor4" gear="0 0 1 0 0 0.0201"/>
  </actuator>
</mujoco>
