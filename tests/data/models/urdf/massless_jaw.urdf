<?xml version="1.0"?>
<!-- a gripper whose jaw moves a massless link: M would be singular -->
<robot name="jaw">
  <link name="world"/>
  <link name="arm"><inertial><mass value="2"/><origin xyz="0.3 0 0"/></inertial></link>
  <link name="jaw"/>
  <joint name="shoulder" type="revolute"><parent link="world"/><child link="arm"/><axis xyz="0 1 0"/></joint>
  <joint name="jaw_joint" type="prismatic"><parent link="arm"/><child link="jaw"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/></joint>
</robot>
