<?xml version="1.0"?>
<robot name="drone">
  <link name="world"/>
  <link name="body"><inertial><mass value="1.5"/><inertia ixx="0.01" iyy="0.01" izz="0.02"/></inertial></link>
  <joint name="free" type="floating"><parent link="world"/><child link="body"/></joint>
</robot>
