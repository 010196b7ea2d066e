<?xml version="1.0"?>
<!-- A two-link arm whose second joint mimics the first: q2 = 0.5 q1 + 0.1 (one independent
     coordinate). Links of 1 m, 1 kg at each link's end, 0.01 kg m^2 about it; both axes along y,
     so gravity (-z) acts. Hand-written for armdyn's documentation and tests (issue #30); same
     licence as the repository (MIT OR Apache-2.0). -->
<robot name="two_link_mimic">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="1 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="1 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
    <mimic joint="joint1" multiplier="0.5" offset="0.1"/>
  </joint>
</robot>
