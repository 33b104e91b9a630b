<?xml version="1.0"?>
<robot name="neg">
  <link name="world"/>
  <link name="arm">
    <inertial><mass value="1"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0.02"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="arm"/><axis xyz="0 0 1"/></joint>
</robot>
