<!-- 1-DOF FSMM of report Fig 3.2: an end-effector mass on a prismatic force actuator,
     mounted on a base held by a spring and a damper. The actuator's reaction acts on the
     base because the actuator drives the relative joint ee_x. Masses, spring and damper
     are overwritten per episode; the values here are the report's example (Figs 3.7-3.16).
     The wall force is applied by fsmm_gym.physics (contacts are disabled): the geoms are
     visual only. -->
<mujoco model="fsmm_1d">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="Euler">
    <flag contact="disable"/>
  </option>
  <visual>
    <global offwidth="1280" offheight="1280"/>
  </visual>
  <worldbody>
    <light name="key_light" pos="0 -1 2" dir="0 1 -2"/>
    <!-- render_mode's default camera: fixed in the world, looking down on base, end-effector and wall -->
    <camera name="overview" pos="-0.05 -0.26 0.55" xyaxes="1 0 0 0 0.87 0.5"/>
    <geom name="floor" type="plane" size="1 1 0.05" rgba="0.85 0.85 0.85 1" contype="0" conaffinity="0"/>
    <body name="wall" pos="0.05 0 0.1">
      <geom name="wall_surface" type="box" pos="0.01 0 0" size="0.01 0.15 0.1" rgba="0.6 0.4 0.3 1" contype="0" conaffinity="0"/>
    </body>
    <body name="base" pos="0 0 0.1">
      <joint name="base_x" type="slide" axis="1 0 0" stiffness="37500" damping="150"/>
      <geom name="base_plate" type="box" pos="-0.1 0 -0.05" size="0.1 0.1 0.01" mass="15" rgba="0.3 0.3 0.6 1" contype="0" conaffinity="0"/>
      <site name="accelerometer" pos="-0.1 0 -0.06" size="0.005"/>
      <body name="end_effector" pos="0 0 0">
        <joint name="ee_x" type="slide" axis="1 0 0"/>
        <geom name="ee_block" type="box" pos="0.025 0 0" size="0.025 0.025 0.025" mass="10" rgba="0.8 0.3 0.2 1" contype="0" conaffinity="0"/>
        <site name="ft_sensor" pos="0.05 0 0" size="0.005"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="ee_force" joint="ee_x" ctrlrange="-500 500"/>
  </actuator>
</mujoco>
