<?xml version="1.0"?>
<!-- names that are no body name: renamed, each rename reported -->
<robot name="names">
  <link name="world"/>
  <link name="base"><inertial><mass value="1"/></inertial></link>
  <link name="arm-1"><inertial><mass value="1"/></inertial></link>
  <link name="arm_1"><inertial><mass value="1"/></inertial></link>
  <link name="arm.1"><inertial><mass value="1"/></inertial></link>
  <link name="sqrt"/>
  <link name="fm_tool"/>
  <link name="base_"/>
  <joint name="j0" type="fixed"><parent link="world"/><child link="base"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm-1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="arm-1"/><child link="arm_1"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="j3" type="prismatic"><parent link="arm_1"/><child link="arm.1"/>
    <origin xyz="0.5 0 0"/></joint>
  <joint name="j4" type="fixed"><parent link="arm.1"/><child link="sqrt"/></joint>
  <joint name="j5" type="fixed"><parent link="sqrt"/><child link="fm_tool"/></joint>
  <joint name="j6" type="fixed"><parent link="world"/><child link="base_"/></joint>
</robot>
