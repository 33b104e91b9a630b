<?xml version="1.0"?>
<!-- a kinematics-only arm whose mesh has a hole: it bounds no solid -->
<robot name="kin_bad">
  <link name="world"/>
  <link name="arm">
    <collision><geometry>
      <mesh filename="meshes/open_box.stl"/>
    </geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="world"/><child link="arm"/><axis xyz="0 0 1"/>
  </joint>
</robot>
