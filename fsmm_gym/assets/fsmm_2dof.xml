<!-- 2-DOF lab-scale FSMM of report Table 4.1 and Fig 4.4: a platform on two horizontal
     translational DOF (springs and dampers set per episode) carrying a two-link arm that
     moves in the horizontal plane. Link masses, centre-of-mass positions and inertias
     about the centre of mass are those of Table 4.1; joint armature is the reflected
     rotor inertia and the actuator limits the peak torques derived in fsmm_gym/rig.py.
     The F/T sensor sits at the tip of arm 2, the accelerometer under the platform.
     The wall (surface normal -X) force is applied by fsmm_gym.physics; contacts are
     disabled and the geoms are visual only. -->
<mujoco model="fsmm_2dof">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="Euler">
    <flag contact="disable"/>
  </option>
  <visual>
    <global offwidth="1280" offheight="1280"/>
  </visual>
  <worldbody>
    <light name="key_light" pos="0 -1 2" dir="0 1 -2"/>
    <!-- render_mode's default camera: fixed in the world, looking down on platform, arm and wall -->
    <camera name="overview" pos="0.06 -0.36 0.9" xyaxes="1 0 0 0 0.87 0.5"/>
    <geom name="floor" type="plane" size="1 1 0.05" rgba="0.85 0.85 0.85 1" contype="0" conaffinity="0"/>
    <body name="wall" pos="0.2577 -0.0279 0.3">
      <geom name="wall_surface" type="box" pos="0.01 0 0" size="0.01 0.2 0.05" rgba="0.6 0.4 0.3 1" contype="0" conaffinity="0"/>
    </body>
    <body name="platform" pos="0 0 0.3">
      <joint name="base_x" type="slide" axis="1 0 0" stiffness="41975" damping="95"/>
      <joint name="base_y" type="slide" axis="0 1 0" stiffness="41975" damping="95"/>
      <geom name="platform_plate" type="box" pos="0 0 -0.05" size="0.15 0.15 0.006" mass="11.97" rgba="0.3 0.3 0.6 1" contype="0" conaffinity="0"/>
      <site name="accelerometer" pos="0 0 -0.06" size="0.005"/>
      <body name="arm1" pos="0 0 0">
        <joint name="joint1" type="hinge" axis="0 0 1" armature="0.26"/>
        <inertial pos="0.0524 0 0" mass="6.97" diaginertia="0.01 0.2262 0.2262"/>
        <geom name="arm1_link" type="capsule" fromto="-0.05 0 0 0.202 0 0" size="0.015" rgba="0.7 0.7 0.7 1" contype="0" conaffinity="0" mass="0"/>
        <body name="arm2" pos="0.202 0 0">
          <joint name="joint2" type="hinge" axis="0 0 1" armature="0.0021"/>
          <inertial pos="0.1288 0 0" mass="2.76" diaginertia="0.001 0.0098 0.0098"/>
          <geom name="arm2_link" type="capsule" fromto="0 0 0 0.1625 0 0" size="0.012" rgba="0.8 0.3 0.2 1" contype="0" conaffinity="0" mass="0"/>
          <site name="ft_sensor" pos="0.1625 0 0" size="0.008"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="joint1_motor" joint="joint1" ctrlrange="-271.815 271.815"/>
    <motor name="joint2_motor" joint="joint2" ctrlrange="-14.0508 14.0508"/>
  </actuator>
</mujoco>
