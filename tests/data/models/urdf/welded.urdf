<?xml version="1.0"?>
<!-- inertials no mass distribution has, on links welded to the base (the
     antennas of TIAGo's base): they cannot reach M, so they are not
     imported, with a note; on a link that moves they are refused -->
<robot name="welded">
  <link name="world"/>
  <link name="antenna">
    <inertial><mass value="0.1"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0.02"/></inertial>
  </link>
  <link name="arm">
    <inertial><mass value="1"/><origin xyz="0.2 0 0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>
  </link>
  <link name="camera">
    <inertial><mass value="-0.2"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001"/></inertial>
  </link>
  <joint name="mount" type="fixed"><parent link="world"/><child link="antenna"/>
    <origin xyz="0 0 0.5"/></joint>
  <joint name="j1" type="revolute"><parent link="world"/><child link="arm"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="pan" type="revolute"><parent link="world"/><child link="camera"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/></joint>
</robot>
