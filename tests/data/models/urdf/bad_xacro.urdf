<?xml version="1.0"?>
<robot name="ur5" xmlns:xacro="http://wiki.ros.org/xacro">
  <xacro:include filename="$(find ur_description)/urdf/ur5.urdf.xacro"/>
  <xacro:ur5_robot prefix="" joint_limited="false"/>
  <link name="world"/>
</robot>
