<?xml version="1.0"?>
<!-- <limit> and <dynamics> of every kind -->
<robot name="limits">
  <link name="world"/>
  <link name="l1"><inertial><mass value="3"/><origin xyz="0 0 0.2"/>
    <inertia ixx="0.03" iyy="0.03" izz="0.01"/></inertial></link>
  <link name="l2"><inertial><mass value="2"/><origin xyz="0.2 0 0"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.02"/></inertial></link>
  <link name="l3"><inertial><mass value="1"/><origin xyz="0.1 0 0"/>
    <inertia ixx="0.005" iyy="0.005" izz="0.005"/></inertial></link>
  <link name="l4"><inertial><mass value="0.5"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="world"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="87" velocity="2.175"/>
    <dynamics damping="0.5" friction="1.25"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-1.7628" upper="1.7628" effort="0" velocity="2.175"/>
    <dynamics damping="0.1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0" effort="12" velocity="-1"/></joint>
  <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <dynamics friction="3"/></joint>
</robot>
