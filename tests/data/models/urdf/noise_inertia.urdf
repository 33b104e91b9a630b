<?xml version="1.0"?>
<!-- inertia entries that are a tool's rounding noise for zero (iCub's
     reduced model writes -5.42101e-20 and 1.35525e-20): a point mass -->
<robot name="noise">
  <link name="root"/>
  <link name="hip">
    <inertial><mass value="0.5"/><origin xyz="0 0 -0.1"/>
      <inertia ixx="-5.42101e-20" iyy="-5.42101e-20" izz="0" ixz="1.35525e-20"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="root"/><child link="hip"/>
    <axis xyz="0 1 0"/></joint>
</robot>
