<?xml version="1.0"?>
<!-- a kinematics-only arm with a COLLADA mesh, which is not read -->
<robot name="kin_dae">
  <link name="world"/>
  <link name="arm">
    <collision><geometry>
      <mesh filename="meshes/link.dae"/>
    </geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="world"/><child link="arm"/><axis xyz="0 0 1"/>
  </joint>
</robot>
