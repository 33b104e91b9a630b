<?xml version="1.0"?>
<!-- a kinematics-only arm whose mesh is in millimetres and has no scale:
     a link of 1.7e5 m^3, which the importer warns about -->
<robot name="kin_mm">
  <link name="world"/>
  <link name="arm">
    <collision><geometry>
      <mesh filename="meshes/tet_mm.obj"/>
    </geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="world"/><child link="arm"/><axis xyz="0 0 1"/>
  </joint>
</robot>
