<?xml version="1.0"?>
<!-- 40-DOF serial chain, made by scripts/make-chain-urdf.sh 40 -->
<robot name="chain40">
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.0100 -0.0050 0.0520" rpy="0.110 -0.200 0.280"/>
      <mass value="1.250"/>
      <inertia ixx="0.01100" iyy="0.01350" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.0200 0.0000 0.0540" rpy="0.120 -0.200 0.260"/>
      <mass value="1.500"/>
      <inertia ixx="0.01200" iyy="0.01500" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.0000 -0.0050 0.0560" rpy="0.130 -0.200 0.240"/>
      <mass value="1.750"/>
      <inertia ixx="0.01300" iyy="0.01200" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.0100 0.0000 0.0580" rpy="0.100 -0.200 0.220"/>
      <mass value="2.000"/>
      <inertia ixx="0.01400" iyy="0.01350" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0.0200 -0.0050 0.0500" rpy="0.110 -0.200 0.200"/>
      <mass value="1.000"/>
      <inertia ixx="0.01500" iyy="0.01500" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0520" rpy="0.120 -0.200 0.300"/>
      <mass value="1.250"/>
      <inertia ixx="0.01600" iyy="0.01200" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link7">
    <inertial>
      <origin xyz="0.0100 -0.0050 0.0540" rpy="0.130 -0.200 0.280"/>
      <mass value="1.500"/>
      <inertia ixx="0.01000" iyy="0.01350" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link8">
    <inertial>
      <origin xyz="0.0200 0.0000 0.0560" rpy="0.100 -0.200 0.260"/>
      <mass value="1.750"/>
      <inertia ixx="0.01100" iyy="0.01500" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link9">
    <inertial>
      <origin xyz="0.0000 -0.0050 0.0580" rpy="0.110 -0.200 0.240"/>
      <mass value="2.000"/>
      <inertia ixx="0.01200" iyy="0.01200" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link10">
    <inertial>
      <origin xyz="0.0100 0.0000 0.0500" rpy="0.120 -0.200 0.220"/>
      <mass value="1.000"/>
      <inertia ixx="0.01300" iyy="0.01350" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link11">
    <inertial>
      <origin xyz="0.0200 -0.0050 0.0520" rpy="0.130 -0.200 0.200"/>
      <mass value="1.250"/>
      <inertia ixx="0.01400" iyy="0.01500" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link12">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0540" rpy="0.100 -0.200 0.300"/>
      <mass value="1.500"/>
      <inertia ixx="0.01500" iyy="0.01200" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link13">
    <inertial>
      <origin xyz="0.0100 -0.0050 0.0560" rpy="0.110 -0.200 0.280"/>
      <mass value="1.750"/>
      <inertia ixx="0.01600" iyy="0.01350" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link14">
    <inertial>
      <origin xyz="0.0200 0.0000 0.0580" rpy="0.120 -0.200 0.260"/>
      <mass value="2.000"/>
      <inertia ixx="0.01000" iyy="0.01500" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link15">
    <inertial>
      <origin xyz="0.0000 -0.0050 0.0500" rpy="0.130 -0.200 0.240"/>
      <mass value="1.000"/>
      <inertia ixx="0.01100" iyy="0.01200" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link16">
    <inertial>
      <origin xyz="0.0100 0.0000 0.0520" rpy="0.100 -0.200 0.220"/>
      <mass value="1.250"/>
      <inertia ixx="0.01200" iyy="0.01350" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link17">
    <inertial>
      <origin xyz="0.0200 -0.0050 0.0540" rpy="0.110 -0.200 0.200"/>
      <mass value="1.500"/>
      <inertia ixx="0.01300" iyy="0.01500" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link18">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0560" rpy="0.120 -0.200 0.300"/>
      <mass value="1.750"/>
      <inertia ixx="0.01400" iyy="0.01200" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link19">
    <inertial>
      <origin xyz="0.0100 -0.0050 0.0580" rpy="0.130 -0.200 0.280"/>
      <mass value="2.000"/>
      <inertia ixx="0.01500" iyy="0.01350" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link20">
    <inertial>
      <origin xyz="0.0200 0.0000 0.0500" rpy="0.100 -0.200 0.260"/>
      <mass value="1.000"/>
      <inertia ixx="0.01600" iyy="0.01500" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link21">
    <inertial>
      <origin xyz="0.0000 -0.0050 0.0520" rpy="0.110 -0.200 0.240"/>
      <mass value="1.250"/>
      <inertia ixx="0.01000" iyy="0.01200" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link22">
    <inertial>
      <origin xyz="0.0100 0.0000 0.0540" rpy="0.120 -0.200 0.220"/>
      <mass value="1.500"/>
      <inertia ixx="0.01100" iyy="0.01350" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link23">
    <inertial>
      <origin xyz="0.0200 -0.0050 0.0560" rpy="0.130 -0.200 0.200"/>
      <mass value="1.750"/>
      <inertia ixx="0.01200" iyy="0.01500" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link24">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0580" rpy="0.100 -0.200 0.300"/>
      <mass value="2.000"/>
      <inertia ixx="0.01300" iyy="0.01200" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link25">
    <inertial>
      <origin xyz="0.0100 -0.0050 0.0500" rpy="0.110 -0.200 0.280"/>
      <mass value="1.000"/>
      <inertia ixx="0.01400" iyy="0.01350" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link26">
    <inertial>
      <origin xyz="0.0200 0.0000 0.0520" rpy="0.120 -0.200 0.260"/>
      <mass value="1.250"/>
      <inertia ixx="0.01500" iyy="0.01500" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link27">
    <inertial>
      <origin xyz="0.0000 -0.0050 0.0540" rpy="0.130 -0.200 0.240"/>
      <mass value="1.500"/>
      <inertia ixx="0.01600" iyy="0.01200" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link28">
    <inertial>
      <origin xyz="0.0100 0.0000 0.0560" rpy="0.100 -0.200 0.220"/>
      <mass value="1.750"/>
      <inertia ixx="0.01000" iyy="0.01350" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link29">
    <inertial>
      <origin xyz="0.0200 -0.0050 0.0580" rpy="0.110 -0.200 0.200"/>
      <mass value="2.000"/>
      <inertia ixx="0.01100" iyy="0.01500" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link30">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0500" rpy="0.120 -0.200 0.300"/>
      <mass value="1.000"/>
      <inertia ixx="0.01200" iyy="0.01200" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link31">
    <inertial>
      <origin xyz="0.0100 -0.0050 0.0520" rpy="0.130 -0.200 0.280"/>
      <mass value="1.250"/>
      <inertia ixx="0.01300" iyy="0.01350" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link32">
    <inertial>
      <origin xyz="0.0200 0.0000 0.0540" rpy="0.100 -0.200 0.260"/>
      <mass value="1.500"/>
      <inertia ixx="0.01400" iyy="0.01500" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link33">
    <inertial>
      <origin xyz="0.0000 -0.0050 0.0560" rpy="0.110 -0.200 0.240"/>
      <mass value="1.750"/>
      <inertia ixx="0.01500" iyy="0.01200" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link34">
    <inertial>
      <origin xyz="0.0100 0.0000 0.0580" rpy="0.120 -0.200 0.220"/>
      <mass value="2.000"/>
      <inertia ixx="0.01600" iyy="0.01350" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link35">
    <inertial>
      <origin xyz="0.0200 -0.0050 0.0500" rpy="0.130 -0.200 0.200"/>
      <mass value="1.000"/>
      <inertia ixx="0.01000" iyy="0.01500" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link36">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0520" rpy="0.100 -0.200 0.300"/>
      <mass value="1.250"/>
      <inertia ixx="0.01100" iyy="0.01200" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link37">
    <inertial>
      <origin xyz="0.0100 -0.0050 0.0540" rpy="0.110 -0.200 0.280"/>
      <mass value="1.500"/>
      <inertia ixx="0.01200" iyy="0.01350" izz="0.00650" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link38">
    <inertial>
      <origin xyz="0.0200 0.0000 0.0560" rpy="0.120 -0.200 0.260"/>
      <mass value="1.750"/>
      <inertia ixx="0.01300" iyy="0.01500" izz="0.00700" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link39">
    <inertial>
      <origin xyz="0.0000 -0.0050 0.0580" rpy="0.130 -0.200 0.240"/>
      <mass value="2.000"/>
      <inertia ixx="0.01400" iyy="0.01200" izz="0.00750" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link40">
    <inertial>
      <origin xyz="0.0100 0.0000 0.0500" rpy="0.100 -0.200 0.220"/>
      <mass value="1.000"/>
      <inertia ixx="0.01500" iyy="0.01350" izz="0.00600" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.000 0.000 0.300" rpy="0.050 -0.030 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.000 -0.060 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.050 -0.000 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.000 -0.030 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.050 -0.060 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.000 -0.000 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.050 -0.030 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j8" type="revolute">
    <parent link="link7"/>
    <child link="link8"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.000 -0.060 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j9" type="revolute">
    <parent link="link8"/>
    <child link="link9"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.050 -0.000 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j10" type="revolute">
    <parent link="link9"/>
    <child link="link10"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.000 -0.030 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j11" type="revolute">
    <parent link="link10"/>
    <child link="link11"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.050 -0.060 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j12" type="revolute">
    <parent link="link11"/>
    <child link="link12"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.000 -0.000 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j13" type="revolute">
    <parent link="link12"/>
    <child link="link13"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.050 -0.030 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j14" type="revolute">
    <parent link="link13"/>
    <child link="link14"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.000 -0.060 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j15" type="revolute">
    <parent link="link14"/>
    <child link="link15"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.050 -0.000 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j16" type="revolute">
    <parent link="link15"/>
    <child link="link16"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.000 -0.030 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j17" type="revolute">
    <parent link="link16"/>
    <child link="link17"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.050 -0.060 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j18" type="revolute">
    <parent link="link17"/>
    <child link="link18"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.000 -0.000 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j19" type="revolute">
    <parent link="link18"/>
    <child link="link19"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.050 -0.030 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j20" type="revolute">
    <parent link="link19"/>
    <child link="link20"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.000 -0.060 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j21" type="revolute">
    <parent link="link20"/>
    <child link="link21"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.050 -0.000 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j22" type="revolute">
    <parent link="link21"/>
    <child link="link22"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.000 -0.030 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j23" type="revolute">
    <parent link="link22"/>
    <child link="link23"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.050 -0.060 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j24" type="revolute">
    <parent link="link23"/>
    <child link="link24"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.000 -0.000 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j25" type="revolute">
    <parent link="link24"/>
    <child link="link25"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.050 -0.030 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j26" type="revolute">
    <parent link="link25"/>
    <child link="link26"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.000 -0.060 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j27" type="revolute">
    <parent link="link26"/>
    <child link="link27"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.050 -0.000 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j28" type="revolute">
    <parent link="link27"/>
    <child link="link28"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.000 -0.030 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j29" type="revolute">
    <parent link="link28"/>
    <child link="link29"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.050 -0.060 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j30" type="revolute">
    <parent link="link29"/>
    <child link="link30"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.000 -0.000 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j31" type="revolute">
    <parent link="link30"/>
    <child link="link31"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.050 -0.030 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j32" type="revolute">
    <parent link="link31"/>
    <child link="link32"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.000 -0.060 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j33" type="revolute">
    <parent link="link32"/>
    <child link="link33"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.050 -0.000 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j34" type="revolute">
    <parent link="link33"/>
    <child link="link34"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.000 -0.030 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j35" type="revolute">
    <parent link="link34"/>
    <child link="link35"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.050 -0.060 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j36" type="revolute">
    <parent link="link35"/>
    <child link="link36"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.000 -0.000 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j37" type="revolute">
    <parent link="link36"/>
    <child link="link37"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.050 -0.030 0.100"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j38" type="revolute">
    <parent link="link37"/>
    <child link="link38"/>
    <origin xyz="0.040 0.010 0.100" rpy="0.000 -0.060 0.100"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j39" type="revolute">
    <parent link="link38"/>
    <child link="link39"/>
    <origin xyz="0.000 0.010 0.100" rpy="0.050 -0.000 0.100"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <joint name="j40" type="revolute">
    <parent link="link39"/>
    <child link="link40"/>
    <origin xyz="0.020 0.010 0.100" rpy="0.000 -0.030 0.100"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
</robot>
