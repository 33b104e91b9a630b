<?xml version="1.0"?>
<!-- a <robot> without a name (as UR3's expanded URDF): named after the file -->
<robot>
  <link name="world"/>
  <link name="arm"><inertial><mass value="2"/><origin xyz="0.3 0 0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="arm"/><axis xyz="0 1 0"/></joint>
</robot>
