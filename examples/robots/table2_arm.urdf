<?xml version="1.0"?>
<!-- The paper's two-link arm of Tables II-IV (links 0.1 m) with the masses, inertias and
     dampings springtune's planar examples assume (examples/README.md), written as URDF: both
     joints turn about z, so the arm moves in the x-y plane like the planar "horizontal" arm.
     urdf_table2_sea_j2.json solves the Table II task on it; it gives the springs of
     table2_sea_j2.json. -->
<robot name="table2_arm">
  <link name="base_link"/>
  <joint name="shoulder" type="continuous">
    <parent link="base_link"/>
    <child link="upper_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.011"/>
  </joint>
  <link name="upper_link">
    <inertial>
      <origin xyz="0.08 0 0" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.00064" iyz="0" izz="0.00064"/>
    </inertial>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="upper_link"/>
    <child link="fore_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.005"/>
  </joint>
  <link name="fore_link">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="fore_link"/>
    <child link="tool0"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
