<?xml version="1.0"?>
<!-- One body with a diagonal principal inertia turned by a general inertial
     rpy, hung on three revolute joints about x, y and z at one point, so
     that at q = 0 the angular velocity is qd itself and M(0) is the body's
     inertia about that point in world axes:
         M(0) = R diag(Ixx, Iyy, Izz) R^T + m (|c|^2 1 - c c^T),
         R = Rz(yaw) Ry(pitch) Rx(roll)  (URDF: fixed axes x, y, z),
     c the inertial origin.  R and R^T give different M here; the expected
     values are computed in tests/cli/urdf_inertia.sh. -->
<robot name="inertial_rpy">
  <link name="world"/>
  <link name="gimbal_x"/>
  <link name="gimbal_y"/>
  <link name="body">
    <inertial>
      <origin xyz="0.02 -0.03 0.05" rpy="0.4 -0.7 1.1"/>
      <mass value="3"/>
      <inertia ixx="0.02" iyy="0.04" izz="0.05" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="rx" type="continuous">
    <parent link="world"/><child link="gimbal_x"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="ry" type="continuous">
    <parent link="gimbal_x"/><child link="gimbal_y"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="rz" type="continuous">
    <parent link="gimbal_y"/><child link="body"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
