<?xml version="1.0"?>
<robot name="arm">
  <link name="world"/>
  <link name="a"><inertial><mass value="1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="world"/><child link="a"/>
    <origin xyz="0 0 ${shoulder_height}"/><axis xyz="0 0 1"/></joint>
</robot>
