<?xml version="1.0"?>
<!-- two links geared by a mimic joint: q_b = -0.5 q_a + 0.3; axes along y,
     gravity along -z (test_urdf.c has M and the gravity torque by hand) -->
<robot name="gear">
  <link name="world"/>
  <link name="a">
    <inertial><mass value="2"/><origin xyz="0.3 0 0"/>
      <inertia ixx="0.01" iyy="0.05" izz="0.05"/></inertial>
  </link>
  <link name="b">
    <inertial><mass value="1.5"/><origin xyz="0.2 0 0"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.02"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="ja" type="revolute"><parent link="world"/><child link="a"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2.5" effort="40" velocity="3"/></joint>
  <joint name="jb" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="3"/>
    <mimic joint="ja" multiplier="-0.5" offset="0.3"/></joint>
  <joint name="jt" type="fixed"><parent link="b"/><child link="tip"/>
    <origin xyz="0.4 0 0"/></joint>
</robot>
