<?xml version="1.0"?>
<!-- a point-like body on its axis whose izz is below zero within the
     rounding of its digits: kept, but M = izz < 0 -->
<robot name="notspd">
  <link name="world"/>
  <link name="disc">
    <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="-1e-5"/></inertial>
  </link>
  <joint name="spin" type="continuous"><parent link="world"/><child link="disc"/><axis xyz="0 0 1"/></joint>
</robot>
