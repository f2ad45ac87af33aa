<?xml version="1.0"?>
<!-- A UR5-class 6-DoF arm: Universal Robots' published UR5 kinematics and link masses, with the
     frames of ROS-Industrial's ur_description (ur5.urdf.xacro, expanded):
       d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 m
       (d4 = 0.13585 - 0.1197 + 0.093),
       masses 4.0 (base), 3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg.
     Inertias are solid cylinders of radius 0.06 m (0.0375 m for wrist 3) along each link, the
     way ur_description computes them (base and shoulder equal its values; the upper arm and
     forearm here use lengths -a2 and -a3 with their centres of mass at mid-length, so they
     differ from its figures). Joint limits ±2π rad; a modest viscous damping of
     0.5 N·m·s/rad per joint (not a UR figure: a placeholder for gear losses). tool0 is the
     flange frame (the default tip). -->
<robot name="ur5">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.00443333333" ixy="0" ixz="0" iyy="0.00443333333" iyz="0" izz="0.0072"/>
    </inertial>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/>
    </inertial>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0 0 0.2125" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.133885835" ixy="0" ixz="0" iyy="0.133885835" iyz="0" izz="0.0151074"/>
    </inertial>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="forearm_link">
    <inertial>
      <origin xyz="0 0 0.196125" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.0312168035" ixy="0" ixz="0" iyy="0.0312168035" iyz="0" izz="0.004095"/>
    </inertial>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <!-- cylinder along y, the joint axis -->
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0021942" iyz="0" izz="0.0025599"/>
    </inertial>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <!-- cylinder along z, the joint axis -->
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0.06505 0" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <!-- cylinder along y, the joint axis -->
      <inertia ixx="8.4695925e-05" ixy="0" ixz="0" iyy="0.000132117187" iyz="0" izz="8.4695925e-05"/>
    </inertial>
  </link>

  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
  </joint>

  <link name="tool0"/>
</robot>
