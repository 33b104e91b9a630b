<?xml version="1.0"?>
<!-- a kinematics-only arm (no <inertial> anywhere): the importer estimates
     each moving link's inertia from its collision geometry, else its
     visual one, at 1000 kg/m^3 (test_urdf.c has the closed forms) -->
<robot name="kin">
  <link name="world">
    <collision><geometry><box size="1 1 1"/></geometry></collision>
  </link>
  <!-- welded to the base: never estimated, it cannot reach M -->
  <link name="pedestal">
    <collision><geometry><box size="0.5 0.5 0.5"/></geometry></collision>
  </link>
  <!-- a box and a cylinder turned to lie along y -->
  <link name="upper">
    <visual><geometry><sphere radius="9"/></geometry></visual>
    <collision>
      <origin xyz="0 0 0.2"/>
      <geometry><box size="0.1 0.2 0.4"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.4" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
  </link>
  <!-- an ASCII STL box, x from 0 to 0.5, found through package:// -->
  <link name="fore">
    <collision>
      <geometry>
        <mesh filename="package://fm_meshes/meshes/bar.stl"/>
      </geometry>
    </collision>
  </link>
  <!-- no collision: its visual sphere -->
  <link name="wrist">
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><sphere radius="0.04"/></geometry>
    </visual>
  </link>
  <!-- an OBJ tetrahedron in millimetres, by a relative path -->
  <link name="hand">
    <collision>
      <geometry>
        <mesh filename="meshes/tet_mm.obj" scale="0.001 0.001 0.001"/>
      </geometry>
    </collision>
  </link>
  <link name="tool0"/>
  <joint name="base_pedestal" type="fixed">
    <parent link="world"/><child link="pedestal"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="world"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <origin xyz="0 0 0.5"/>
    <parent link="upper"/><child link="fore"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="wrist_joint" type="revolute">
    <origin xyz="0.5 0 0"/>
    <parent link="fore"/><child link="wrist"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="hand_joint" type="revolute">
    <origin xyz="0 0 0.1"/>
    <parent link="wrist"/><child link="hand"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="hand"/><child link="tool0"/>
  </joint>
</robot>
