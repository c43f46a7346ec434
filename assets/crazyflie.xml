<!-- Crazyflie 2.1, hand-written for mjswarm.
     One free body whose frame is at the centre of mass (x forward, y left, z up).
     Mass and inertia: mjswarm_env/crazyflie.py (QuadSwarm's identification).
     Collision: one flat disc of radius 0.05 m (group 3). Everything else is visual only
     (contype = conaffinity = 0, group 1) and carries no mass.
     Thrust is applied by the simulator as a body wrench (xfrc_applied), not by actuators:
     per-rotor site actuators cost a Jacobian each and grow with N^2 (DESIGN.md). -->
<mujoco model="crazyflie21">
  <default>
    <default class="cf_visual">
      <geom contype="0" conaffinity="0" group="1" density="0"/>
    </default>
  </default>
  <asset>
    <material name="cf_pcb" rgba="0.08 0.08 0.09 1"/>
    <material name="cf_arm" rgba="0.85 0.85 0.82 1"/>
    <material name="cf_motor" rgba="0.25 0.25 0.27 1"/>
    <material name="cf_prop_ccw" rgba="0.15 0.45 0.95 0.55"/>
    <material name="cf_prop_cw" rgba="0.95 0.35 0.15 0.55"/>
    <material name="cf_led" rgba="0.1 1.0 0.3 1" emission="1"/>
  </asset>
  <worldbody>
    <body name="cf">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="0.028" diaginertia="1.367e-5 1.436e-5 2.656e-5"/>
      <geom name="collision" type="cylinder" size="0.05 0.015" group="3" rgba="1 0 0 0.2"
            condim="3" friction="0.6 0.005 0.0001" density="0"/>
      <!-- PCB and battery -->
      <geom class="cf_visual" type="box" size="0.015 0.015 0.003" material="cf_pcb"/>
      <geom class="cf_visual" type="box" size="0.013 0.008 0.004" pos="0 0 -0.007"
            rgba="0.6 0.6 0.62 1"/>
      <geom class="cf_visual" type="sphere" size="0.003" pos="0.012 0 0.004" material="cf_led"/>
      <!-- arms, motors and propellers, order M1..M4: FR, BR, BL, FL -->
      <geom class="cf_visual" type="capsule" fromto="0 0 0 0.0325 -0.0325 0" size="0.003"
            material="cf_arm"/>
      <geom class="cf_visual" type="capsule" fromto="0 0 0 -0.0325 -0.0325 0" size="0.003"
            material="cf_arm"/>
      <geom class="cf_visual" type="capsule" fromto="0 0 0 -0.0325 0.0325 0" size="0.003"
            material="cf_arm"/>
      <geom class="cf_visual" type="capsule" fromto="0 0 0 0.0325 0.0325 0" size="0.003"
            material="cf_arm"/>
      <geom class="cf_visual" type="cylinder" size="0.004 0.006" pos="0.0325 -0.0325 0.002"
            material="cf_motor"/>
      <geom class="cf_visual" type="cylinder" size="0.004 0.006" pos="-0.0325 -0.0325 0.002"
            material="cf_motor"/>
      <geom class="cf_visual" type="cylinder" size="0.004 0.006" pos="-0.0325 0.0325 0.002"
            material="cf_motor"/>
      <geom class="cf_visual" type="cylinder" size="0.004 0.006" pos="0.0325 0.0325 0.002"
            material="cf_motor"/>
      <geom class="cf_visual" type="cylinder" size="0.0225 0.0005" pos="0.0325 -0.0325 0.009"
            material="cf_prop_ccw"/>
      <geom class="cf_visual" type="cylinder" size="0.0225 0.0005" pos="-0.0325 -0.0325 0.009"
            material="cf_prop_cw"/>
      <geom class="cf_visual" type="cylinder" size="0.0225 0.0005" pos="-0.0325 0.0325 0.009"
            material="cf_prop_ccw"/>
      <geom class="cf_visual" type="cylinder" size="0.0225 0.0005" pos="0.0325 0.0325 0.009"
            material="cf_prop_cw"/>
      <site name="imu" pos="0 0 0" size="0.002"/>
    </body>
  </worldbody>
</mujoco>
