<?xml version="1.0"?>
<!-- A small biped for the tests: a pelvis, two legs of a hip and a knee each, and a sole
     frame fixed under each shank (as TALOS's left_sole_link), with a tool frame fixed to
     the left sole (a frame on a frame). -->
<robot name="biped_soles">
  <link name="pelvis">
    <inertial>
      <origin xyz="0.01 0 0.05" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0" iyy="0.04" iyz="0.002" izz="0.03"/>
    </inertial>
  </link>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0 0.01 -0.2" rpy="0.1 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0.001" iyy="0.03" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="left_shank">
    <inertial>
      <origin xyz="0.01 0 -0.18" rpy="0 0.2 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.0005" ixz="0" iyy="0.02" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="left_sole_link"/>
  <link name="left_toe"/>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0 -0.01 -0.2" rpy="-0.1 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0.001" iyy="0.03" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="right_shank">
    <inertial>
      <origin xyz="0.01 0 -0.18" rpy="0 0.2 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.0005" ixz="0" iyy="0.02" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="right_sole_link"/>
  <joint name="left_hip" type="revolute">
    <parent link="pelvis"/>
    <child link="left_thigh"/>
    <origin xyz="0 0.1 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="10"/>
  </joint>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="10"/>
  </joint>
  <joint name="left_sole_fix" type="fixed">
    <parent link="left_shank"/>
    <child link="left_sole_link"/>
    <origin xyz="0.03 0.01 -0.38" rpy="0.2 -0.1 0.3"/>
  </joint>
  <joint name="left_toe_fix" type="fixed">
    <parent link="left_sole_link"/>
    <child link="left_toe"/>
    <origin xyz="0.12 0 0" rpy="0 0.3 0"/>
  </joint>
  <joint name="right_hip" type="revolute">
    <parent link="pelvis"/>
    <child link="right_thigh"/>
    <origin xyz="0 -0.1 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="10"/>
  </joint>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="10"/>
  </joint>
  <joint name="right_sole_fix" type="fixed">
    <parent link="right_shank"/>
    <child link="right_sole_link"/>
    <origin xyz="0.02 -0.01 -0.4" rpy="0 0 -0.2"/>
  </joint>
</robot>
