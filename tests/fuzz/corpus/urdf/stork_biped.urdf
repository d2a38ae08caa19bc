<?xml version="1.0"?>
<!-- Stork biped: 10 actuated joints, 45 kg (torso 22 kg, each leg 11.5 kg).
     Frames: x forward, y left, z up; SI units, radians. The torso frame sits at the midpoint
     of the two hip-yaw axes; the foot frame sits at the ankle-pitch axis, 0.05 m above the sole.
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

  <joint name="left_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="left_hip_yaw_link"/>
    <origin xyz="0 0.06 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="60" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="left_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.001"/>
    </inertial>
  </link>

  <joint name="left_hip_roll" type="revolute">
    <parent link="left_hip_yaw_link"/>
    <child link="left_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.6" effort="150" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="left_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
  </link>

  <joint name="left_hip_pitch" type="revolute">
    <parent link="left_hip_roll_link"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="1.0" effort="200" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="left_thigh">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0325" ixy="0" ixz="0" iyy="0.0325" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.30"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.30"/></geometry>
    </collision>
  </link>

  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.4" effort="250" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="left_shank">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.02802" ixy="0" ixz="0" iyy="0.02802" iyz="0" izz="0.00354"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.30"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.30"/></geometry>
    </collision>
  </link>

  <joint name="left_ankle_pitch" type="revolute">
    <parent link="left_shank"/>
    <child link="left_foot"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="120" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="left_foot">
    <inertial>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00193" ixy="0" ixz="0" iyy="0.00833" iyz="0" izz="0.00973"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.22 0.10 0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.22 0.10 0.04"/></geometry>
    </collision>
  </link>

  <joint name="right_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="right_hip_yaw_link"/>
    <origin xyz="0 -0.06 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="60" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="right_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.001"/>
    </inertial>
  </link>

  <joint name="right_hip_roll" type="revolute">
    <parent link="right_hip_yaw_link"/>
    <child link="right_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.35" effort="150" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="right_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
  </link>

  <joint name="right_hip_pitch" type="revolute">
    <parent link="right_hip_roll_link"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="1.0" effort="200" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="right_thigh">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0325" ixy="0" ixz="0" iyy="0.0325" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.30"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.30"/></geometry>
    </collision>
  </link>

  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.4" effort="250" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="right_shank">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.02802" ixy="0" ixz="0" iyy="0.02802" iyz="0" izz="0.00354"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.30"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.30"/></geometry>
    </collision>
  </link>

  <joint name="right_ankle_pitch" type="revolute">
    <parent link="right_shank"/>
    <child link="right_foot"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="120" velocity="12"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="right_foot">
    <inertial>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00193" ixy="0" ixz="0" iyy="0.00833" iyz="0" izz="0.00973"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.22 0.10 0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.22 0.10 0.04"/></geometry>
    </collision>
  </link>

</robot>
