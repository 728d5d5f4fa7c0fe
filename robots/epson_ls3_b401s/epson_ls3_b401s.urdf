<?xml version="1.0"?>
<!-- Epson LS3-B401S (SCARA): written by reachlab (`cargo xtask robots`) from the kinematic numbers of the
     paper's robot model (modified DH, RoLE joint limits, OBB colliders). Joint frames are the
     modified-DH frames; collision boxes are the paper's OBBs in the frame each belongs to;
     visual geometry is reachlab's own (boxes and cylinders, no vendor meshes). -->
<robot name="epson_ls3_b401s">
  <material name="link"><color rgba="0.94 0.94 0.92 1"/></material>
  <material name="joint"><color rgba="0.35 0.38 0.42 1"/></material>
  <material name="base"><color rgba="0.30 0.31 0.33 1"/></material>
  <link name="world">
  </link>
  <joint name="world_to_base" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <link name="base_link">
    <visual>
      <origin xyz="0 -0.05875 0.0983" rpy="0 0 0"/>
      <geometry><box size="0.14 0.2265 0.1966"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base">
      <origin xyz="0 -0.05875 0.0983" rpy="0 0 0"/>
      <geometry><box size="0.14 0.2265 0.1966"/></geometry>
    </collision>
  </link>
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.1731" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.303834612632515" upper="2.303834612632515" velocity="6.28" effort="88.0"/>
  </joint>
  <link name="link_1">
    <visual name="joint_1_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.101"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.11001 0 0.019" rpy="0 0 0"/>
      <geometry><box size="0.31957 0.09958 0.054"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_1">
      <origin xyz="0.11001 0 0.019" rpy="0 0 0"/>
      <geometry><box size="0.31957 0.09958 0.054"/></geometry>
    </collision>
  </link>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.225 0 0.0499" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.4609142453120048" upper="2.4609142453120048" velocity="6.28" effort="88.0"/>
  </joint>
  <link name="link_2">
    <visual name="joint_2_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.132"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.08931 0 0.10894" rpy="0 0 0"/>
      <geometry><box size="0.26735 0.13073 0.28968"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_2">
      <origin xyz="0.08931 0 0.10894" rpy="0 0 0"/>
      <geometry><box size="0.26735 0.13073 0.28968"/></geometry>
    </collision>
  </link>
  <joint name="joint_3" type="prismatic">
    <origin xyz="0.175 0 0" rpy="3.141592653589793 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="0" upper="0.15" velocity="1.0" effort="44.0"/>
  </joint>
  <link name="link_3">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.002 0.002 0.002"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_3">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.002 0.002 0.002"/></geometry>
    </collision>
  </link>
  <joint name="joint_4" type="revolute">
    <origin xyz="0 0 0.0785" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="12.56" effort="22.0"/>
  </joint>
  <link name="link_4">
    <visual name="joint_4_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.013" length="0.031"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="-1e-5 0 -0.165" rpy="0 0 0"/>
      <geometry><box size="0.02998 0.02999 0.33"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_4">
      <origin xyz="-1e-5 0 -0.165" rpy="0 0 0"/>
      <geometry><box size="0.02998 0.02999 0.33"/></geometry>
    </collision>
  </link>
  <joint name="ee" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="ee_link"/>
  </joint>
  <link name="ee_link"/>
</robot>
