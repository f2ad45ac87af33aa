<?xml version="1.0"?>
<!-- A 3-DoF compliant lab arm with non-aligned axes: base yaw about z, shoulder pitch about y,
     and an elbow whose axis is tilted in its link frame (about (0, 4, 1)/sqrt(17), behind a
     0.1 rad roll of the joint frame). Link inertias are solid cylinders along the link. A
     fixed tool0 frame ends the chain (the default tip). -->
<robot name="three_dof_spatial">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0045" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0064"/>
    </inertial>
  </link>

  <joint name="base_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="30" velocity="3.0"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>

  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.0015"/>
    </inertial>
  </link>

  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0.03 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="30" velocity="3.0"/>
    <dynamics damping="0.05"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00693333333" ixy="0" ixz="0" iyy="0.00693333333" iyz="0" izz="0.0008"/>
    </inertial>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 -0.02 0.28" rpy="0.1 0 0"/>
    <axis xyz="0 0.9701425001453319 0.24253562503633297"/>
    <limit lower="-2.5" upper="2.5" effort="15" velocity="4.0"/>
    <dynamics damping="0.03"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00326" ixy="0" ixz="0" iyy="0.00326" iyz="0" izz="0.00027"/>
    </inertial>
  </link>

  <joint name="tool0_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
  </joint>

  <link name="tool0"/>
</robot>
