<?xmlнннннннннннннннннннннннннннннннннннннннннннн<?xml version="1.0"?>
<!-- Stork biped: 10 actuated joints, 45 kg (torso 22 kg, each leg 11.5 kg).
     Frames: x forward, y left, z up; SI units, radians. The torso frame sits at the midpoint
     of the two hip-yaw axes; the foot нннннframe sits at the ankle-pitch axis, 0.05 m above the sole.
     Sole: 0.22 m x 0.10 m, its centre 0.02 m ahead of the ankle. The torso box spans 0.00 to
     0.42 m above the torso frame, front face at x = +0.10 m (struck by the ball at 0.8 m height). -->
<robot name="stork_biped">
  <link name="torso">
    <inertial>
      <origin xyz="0.02 0 0.18" rpy="0 0 0"/>
      <mass value="22.0"/>
      <inertia ixx="0.4884" ixy="0" ixz="0" iyy="0.39673" iyz="0" izz="0.23833"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.21" rpy="0 0 0"/>
      <geometry><box size="0.20 0.30 0.42"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.21" rpy="0 0 0"/>
      <geometry><box size="0.20 0.30 0.42"/></geometry>
    </collision>
  </link>

  <joint name="neft_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="left_hip_yaw_link"/>
    <origin xyz="0 0.06 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effortнннннннннннннннннннннннннннннннннннннннн="60" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="left_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0нннннннн"/>
  н