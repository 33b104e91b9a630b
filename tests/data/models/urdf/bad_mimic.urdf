<?xml version="1.0"?>
<robot name="tree-bot">
  <link name="arm-1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>
      <mass value="2"/>
      <inertia ixx="0.1" iyy="0.2" izz="0.25" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="world"/>
  <link name="slider"><inertial><mass value="1.5"/></inertial></link>
  <link name="tool"><inertial><mass value="0.5"/><origin xyz="0 0 0.02"/></inertial></link>
  <link name="2nd_arm">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>
  </link>
  <link name="dummy"/>
  <joint name="shoulder" type="continuous">
    <parent link="world"/><child link="arm-1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="arm-1"/><child link="2nd_arm"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 1 0"/>
    <mimic joint="shoulder"/>
  </joint>
  <joint name="rail" type="prismatic">
    <parent link="world"/><child link="slider"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="2nd_arm"/><child link="tool"/>
    <origin xyz="0.3 0 0" rpy="3.141592653589793 0 0"/>
  </joint>
  <joint name="dummy_joint" type="fixed">
    <parent link="arm-1"/><child link="dummy"/>
  </joint>
</robot>
