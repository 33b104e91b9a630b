<?xml version="1.0"?>
<!-- a kinematics-only arm whose mesh lives in a package the importer
     finds only when told: a package path, or ROS_PACKAGE_PATH -->
<robot name="kin_mesh">
  <link name="world"/>
  <link name="arm">
    <collision>
      <geometry>
        <mesh filename="package://fm_elsewhere/bar.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="world"/><child link="arm"/><axis xyz="0 0 1"/>
  </joint>
</robot>
