<?xml version="1.0"?>
<!-- a Panda-like arm: two revolute joints, a hand, two prismatic fingers,
     the second a mimic of the first (franka_description's fingers) -->
<robot name="gripper">
  <link name="link0"/>
  <link name="link1">
    <inertial><origin xyz="0.003875 0.002081 -0.04762"/><mass value="4.970684"/>
      <inertia ixx="0.70337" iyy="0.70661" izz="0.0091170" ixy="-0.00013900" ixz="0.0067720" iyz="0.019169"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="-0.003141 -0.02872 0.003495"/><mass value="0.646926"/>
      <inertia ixx="0.0079620" iyy="2.8110e-02" izz="2.5995e-02" ixy="-3.9250e-3" ixz="1.0254e-02" iyz="7.0400e-04"/></inertial>
  </link>
  <link name="hand">
    <inertial><origin xyz="-0.01 0 0.03"/><mass value="0.73"/>
      <inertia ixx="0.001" iyy="0.0025" izz="0.0017"/></inertial>
  </link>
  <link name="leftfinger">
    <inertial><origin xyz="0 0.01 0.02"/><mass value="0.1"/>
      <inertia ixx="2.375e-05" iyy="2.375e-05" izz="7.5e-06"/></inertial>
  </link>
  <link name="rightfinger">
    <inertial><origin xyz="0 -0.01 0.02"/><mass value="0.1"/>
      <inertia ixx="2.375e-05" iyy="2.375e-05" izz="7.5e-06"/></inertial>
  </link>
  <joint name="joint1" type="revolute"><origin xyz="0 0 0.333"/>
    <parent link="link0"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit effort="87" lower="-2.8973" upper="2.8973" velocity="2.1750"/></joint>
  <joint name="joint2" type="revolute"><origin rpy="-1.57079632679 0 0"/>
    <parent link="link1"/><child link="link2"/><axis xyz="0 0 1"/>
    <limit effort="87" lower="-1.7628" upper="1.7628" velocity="2.1750"/></joint>
  <joint name="hand_joint" type="fixed"><origin xyz="0 -0.3 0" rpy="1.57079632679 0 -0.785398163397"/>
    <parent link="link2"/><child link="hand"/></joint>
  <joint name="finger_joint1" type="prismatic"><origin xyz="0 0 0.0584"/>
    <parent link="hand"/><child link="leftfinger"/><axis xyz="0 1 0"/>
    <limit effort="20" lower="0.0" upper="0.04" velocity="0.2"/></joint>
  <joint name="finger_joint2" type="prismatic"><origin xyz="0 0 0.0584"/>
    <parent link="hand"/><child link="rightfinger"/><axis xyz="0 -1 0"/>
    <limit effort="20" lower="0.0" upper="0.04" velocity="0.2"/>
    <mimic joint="finger_joint1"/></joint>
</robot>
