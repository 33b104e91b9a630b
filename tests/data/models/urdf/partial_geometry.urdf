<?xml version="1.0"?>
<!-- an arm with an <inertial>, and a gripper whose jaws have none: the
     left jaw has a collision box, the right one mimics it and has no
     geometry -->
<robot name="partial">
  <link name="world"/>
  <link name="arm">
    <inertial><mass value="2"/><origin xyz="0.3 0 0"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="left">
    <collision><geometry><box size="0.01 0.02 0.05"/></geometry></collision>
  </link>
  <link name="right"/>
  <joint name="shoulder" type="revolute">
    <parent link="world"/><child link="arm"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="left_joint" type="prismatic">
    <origin xyz="0.5 0 0"/>
    <parent link="arm"/><child link="left"/><axis xyz="0 1 0"/>
    <limit lower="0.01" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <joint name="right_joint" type="prismatic">
    <origin xyz="0.5 0 0"/>
    <parent link="arm"/><child link="right"/><axis xyz="0 1 0"/>
    <mimic joint="left_joint" multiplier="-1"/>
  </joint>
</robot>
