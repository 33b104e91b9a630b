<?xml version="1.0"?>
<!-- inertias as real files have them: the root's is never looked at (iCub),
     a thin rod's izz = 0 is physical (finger_edu), a triangle violation by
     a small margin is kept with a warning (Talos, PR2) -->
<robot name="inertia">
  <link name="root">
    <inertial><mass value="1"/><inertia ixx="-1" iyy="0" izz="5"/></inertial>
  </link>
  <link name="rod">
    <inertial><mass value="0.5"/><origin xyz="0 0 -0.1"/>
      <inertia ixx="0.00012" iyy="0.00012" izz="0.00000"/></inertial>
  </link>
  <link name="plate">
    <inertial><mass value="1"/><origin xyz="0.2 0 0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.021"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="root"/><child link="rod"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="j2" type="revolute"><parent link="rod"/><child link="plate"/>
    <origin xyz="0 0 -0.2"/><axis xyz="0 0 1"/></joint>
</robot>
