<?xml version="1.0"?>
<!-- The planar two-link arm of the paper's Tables II and III (physics.md §1, contract.md's
     example task) as URDF: two links of 0.1 m, 0.2 kg, centre of mass 0.05 m along the link,
     1.7e-4 kg·m² about the joint-parallel axis through the centre of mass, viscous joint
     damping 0.01 N·m·s/rad. Both joints turn about z, the links lie along x: motion in the
     x-y plane. Horizontal plane: task gravity [0, 0, 0] (or the default [0, 0, -9.81], which is
     perpendicular to the plane of motion and does no work); vertical plane: [0, -9.81, 0].
     Continuous joints: no position limits, as in the paper. -->
<robot name="paper_two_link">
  <link name="base_link"/>

  <joint name="joint1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.01"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <!-- a thin rod along x: only izz enters planar motion -->
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.7e-4" iyz="0" izz="1.7e-4"/>
    </inertial>
  </link>

  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.01"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="1.7e-4" iyz="0" izz="1.7e-4"/>
    </inertial>
  </link>

  <!-- The end effector at the end of link 2. -->
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tip"/>
</robot>
