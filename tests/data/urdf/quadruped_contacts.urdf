<?xml version="1.0"?>
<!-- A small quadruped for the contact tests: a trunk and four legs of a hip abduction, a hip
     flexion and a knee each, a foot frame fixed at the end of each shank (FL_foot ...). -->
<robot name="quadruped_feet">
  <link name="trunk">
    <inertial>
      <origin xyz="0.01 -0.005 0.02" rpy="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0.0005" iyy="0.1" iyz="0.0002" izz="0.11"/>
    </inertial>
  </link>
  <link name="FL_hip">
    <inertial><origin xyz="0 0.02 0" rpy="0 0 0"/><mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="FL_thigh">
    <inertial><origin xyz="0.005 0.01 -0.08" rpy="0.05 0 0"/><mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0002" iyy="0.004" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="FL_shank">
    <inertial><origin xyz="0 0 -0.1" rpy="0 0.1 0"/><mass value="0.3"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="FL_foot"/>
  <joint name="FL_hip_x" type="revolute">
    <parent link="trunk"/><child link="FL_hip"/>
    <origin xyz="0.2 0.1 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="50" velocity="20"/>
  </joint>
  <joint name="FL_hip_y" type="revolute">
    <parent link="FL_hip"/><child link="FL_thigh"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="20"/>
  </joint>
  <joint name="FL_knee" type="revolute">
    <parent link="FL_thigh"/><child link="FL_shank"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0" effort="50" velocity="20"/>
  </joint>
  <joint name="FL_foot_fixed" type="fixed">
    <parent link="FL_shank"/><child link="FL_foot"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
  </joint>
  <link name="FR_hip">
    <inertial><origin xyz="0 -0.02 0" rpy="0 0 0"/><mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="FR_thigh">
    <inertial><origin xyz="0.005 -0.01 -0.08" rpy="0.05 0 0"/><mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0002" iyy="0.004" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="FR_shank">
    <inertial><origin xyz="0 0 -0.1" rpy="0 0.1 0"/><mass value="0.3"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="FR_foot"/>
  <joint name="FR_hip_x" type="revolute">
    <parent link="trunk"/><child link="FR_hip"/>
    <origin xyz="0.2 -0.1 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="50" velocity="20"/>
  </joint>
  <joint name="FR_hip_y" type="revolute">
    <parent link="FR_hip"/><child link="FR_thigh"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="20"/>
  </joint>
  <joint name="FR_knee" type="revolute">
    <parent link="FR_thigh"/><child link="FR_shank"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0" effort="50" velocity="20"/>
  </joint>
  <joint name="FR_foot_fixed" type="fixed">
    <parent link="FR_shank"/><child link="FR_foot"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
  </joint>
  <link name="HL_hip">
    <inertial><origin xyz="0 0.02 0" rpy="0 0 0"/><mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="HL_thigh">
    <inertial><origin xyz="0.005 0.01 -0.08" rpy="0.05 0 0"/><mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0002" iyy="0.004" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="HL_shank">
    <inertial><origin xyz="0 0 -0.1" rpy="0 0.1 0"/><mass value="0.3"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="HL_foot"/>
  <joint name="HL_hip_x" type="revolute">
    <parent link="trunk"/><child link="HL_hip"/>
    <origin xyz="-0.2 0.1 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="50" velocity="20"/>
  </joint>
  <joint name="HL_hip_y" type="revolute">
    <parent link="HL_hip"/><child link="HL_thigh"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="20"/>
  </joint>
  <joint name="HL_knee" type="revolute">
    <parent link="HL_thigh"/><child link="HL_shank"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0" effort="50" velocity="20"/>
  </joint>
  <joint name="HL_foot_fixed" type="fixed">
    <parent link="HL_shank"/><child link="HL_foot"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
  </joint>
  <link name="HR_hip">
    <inertial><origin xyz="0 -0.02 0" rpy="0 0 0"/><mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="HR_thigh">
    <inertial><origin xyz="0.005 -0.01 -0.08" rpy="0.05 0 0"/><mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0002" iyy="0.004" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="HR_shank">
    <inertial><origin xyz="0 0 -0.1" rpy="0 0.1 0"/><mass value="0.3"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="HR_foot"/>
  <joint name="HR_hip_x" type="revolute">
    <parent link="trunk"/><child link="HR_hip"/>
    <origin xyz="-0.2 -0.1 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="50" velocity="20"/>
  </joint>
  <joint name="HR_hip_y" type="revolute">
    <parent link="HR_hip"/><child link="HR_thigh"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="20"/>
  </joint>
  <joint name="HR_knee" type="revolute">
    <parent link="HR_thigh"/><child link="HR_shank"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0" effort="50" velocity="20"/>
  </joint>
  <joint name="HR_foot_fixed" type="fixed">
    <parent link="HR_shank"/><child link="HR_foot"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
  </joint>
</robot>
