<!-- REMUS 100-class torpedo UUV (Prestero 2001; reference/uuv_parameters.md). MuJoCo frames: world z-up, body FLU
     (x forward, y port, z up) = Fossen's NED/FRD rotated 180 deg about x; mjtestbed.models.uuv converts in one place.
     One free body with its origin at the centre of buoyancy CB (Prestero's origin, 0.611 m aft of the nose).
     Inertial: m = W/g = 299 N / 9.81 = 30.48 kg (Prestero Table 2.3) at the CG, z_g = 0.0196 m below CB (DTA, GTRI);
     diaginertia about the CG = Prestero's I about CB minus m z_g^2 on I_xx, I_yy (parallel-axis theorem):
     0.177 - 0.0117, 3.45 - 0.0117, 3.45 kg m^2. The loader (uuv.load_torpedo_model) rewrites these from UUVParams.
     The CoM offset also gives the mass matrix its full 21-entry pattern, needed by the added-mass edit
     (mujoco_notes.md §3.2).
     Buoyancy: jointless near-massless child body at CB with gravcomp = B / (eps g) (mujoco_notes.md §5.7): B = 306 N
     up at CB; gravity acts at the CG, so the righting moment is physical and needs no Python.
     Inputs tau = [X, 0, 0, 0, M, N] (FRD) as site motors at CB (mujoco_notes.md §5.5); the FLU gears of M and N are
     negative because FRD y and z point along FLU -y and -z, so ctrl = [X, M, N] in Fossen's convention.
     Added mass, drag, lift and C_A(nu) nu are applied by the plant each step (mass-matrix edit + qfrc_applied).
     No fluid model (density 0), no contacts; geoms are visual only. -->
<mujoco model="torpedo">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.005" gravity="0 0 -9.81" density="0" viscosity="0" integrator="implicitfast">
    <!-- No geom collides and no joint is limited or constrained: the collision and constraint stages are skipped,
         with the same results bit for bit and about 15 % less time per step. Enable both again to add contacts. -->
    <flag contact="disable" constraint="disable"/>
  </option>
  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <default>
    <geom contype="0" conaffinity="0" mass="0" group="1"/>
    <site size="0.01"/>
  </default>
  <worldbody>
    <light pos="0 0 10" dir="0 0 -1" directional="true"/>
    <body name="torpedo" pos="0 0 0">
      <joint name="root" type="free"/>
      <inertial pos="0 0 -0.0196" mass="30.4791" diaginertia="0.16529 3.43829 3.45"/>
      <geom name="hull" type="ellipsoid" size="0.665 0.0955 0.0955" pos="-0.0055 0 0" rgba="0.95 0.8 0.2 1"/>
      <geom name="fin_port" type="box" size="0.04 0.07 0.003" pos="-0.638 0.08 0" rgba="0.2 0.2 0.2 1"/>
      <geom name="fin_stbd" type="box" size="0.04 0.07 0.003" pos="-0.638 -0.08 0" rgba="0.2 0.2 0.2 1"/>
      <geom name="fin_top" type="box" size="0.04 0.003 0.07" pos="-0.638 0 0.08" rgba="0.2 0.2 0.2 1"/>
      <geom name="fin_bottom" type="box" size="0.04 0.003 0.07" pos="-0.638 0 -0.08" rgba="0.2 0.2 0.2 1"/>
      <site name="cb" pos="0 0 0"/>
      <camera name="track" mode="trackcom" pos="-2.5 -2.5 1.2" xyaxes="1 -1 0 0.25 0.25 1"/>
      <body name="buoyancy" pos="0 0 0" gravcomp="311927">
        <inertial pos="0 0 0" mass="0.0001" diaginertia="1e-10 1e-10 1e-10"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="X" site="cb" gear="1 0 0 0 0 0"/>
    <motor name="M" site="cb" gear="0 0 0 0 -1 0"/>
    <motor name="N" site="cb" gear="0 0 0 0 0 -1"/>
  </actuator>
</mujoco>
