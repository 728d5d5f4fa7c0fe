<?xml version="1.0"?>
<!-- ABB IRB 120 on a linear axis: written by reachlab (`cargo xtask robots`) from the kinematic numbers of the
     paper's robot model (modified DH, RoLE joint limits, OBB colliders). Joint frames are the
     modified-DH frames; collision boxes are the paper's OBBs in the frame each belongs to;
     visual geometry is reachlab's own (boxes and cylinders, no vendor meshes). -->
<robot name="abb_irb_120_linear_axis">
  <material name="link"><color rgba="0.93 0.45 0.10 1"/></material>
  <material name="joint"><color rgba="0.25 0.25 0.27 1"/></material>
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
      <origin xyz="-0.33848 -0.03402 0.05515" rpy="0 0 0"/>
      <geometry><box size="1.187 0.32 0.1103"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base">
      <origin xyz="-0.33848 -0.03402 0.05515" rpy="0 0 0"/>
      <geometry><box size="1.187 0.32 0.1103"/></geometry>
    </collision>
  </link>
  <joint name="joint_L" type="prismatic">
    <origin xyz="0 0 0.113" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_L"/>
    <axis xyz="-1.0 0 0"/>
    <limit lower="0" upper="0.8" velocity="0.5" effort="4.0"/>
  </joint>
  <link name="link_L">
    <visual>
      <origin xyz="0.00052 -0.03 -0.0196" rpy="0 0 0"/>
      <geometry><box size="0.18 0.24 0.0392"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_L">
      <origin xyz="0.00052 -0.03 -0.0196" rpy="0 0 0"/>
      <geometry><box size="0.18 0.24 0.0392"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0606 0 0.08317" rpy="0 0 0"/>
      <geometry><box size="0.3012 0.18052 0.16633"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Base_1">
      <origin xyz="-0.0606 0 0.08317" rpy="0 0 0"/>
      <geometry><box size="0.3012 0.18052 0.16633"/></geometry>
    </collision>
  </link>
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.29" rpy="0 0 0"/>
    <parent link="link_L"/>
    <child link="link_1"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.8797932657906435" upper="2.8797932657906435" velocity="4.36" effort="2.0"/>
  </joint>
  <link name="link_1">
    <visual name="joint_1_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.216"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.03631" rpy="0 0 0"/>
      <geometry><box size="0.215 0.217 0.19738"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_1">
      <origin xyz="0 0 -0.03631" rpy="0 0 0"/>
      <geometry><box size="0.215 0.217 0.19738"/></geometry>
    </collision>
  </link>
  <joint name="joint_2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-1.9198621771937625" upper="1.9198621771937625" velocity="4.36" effort="2.0"/>
  </joint>
  <link name="link_2">
    <visual name="joint_2_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.061" length="0.146"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.12301 0 -0.00025" rpy="0 0 0"/>
      <geometry><box size="0.38941 0.14486 0.21926"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_2">
      <origin xyz="0.12301 0 -0.00025" rpy="0 0 0"/>
      <geometry><box size="0.38941 0.14486 0.21926"/></geometry>
    </collision>
  </link>
  <joint name="joint_3" type="revolute">
    <origin xyz="0.27 0 0" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-1.9198621771937625" upper="1.2217304763960306" velocity="4.36" effort="1.0"/>
  </joint>
  <link name="link_3">
    <visual name="joint_3_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.079" length="0.19"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.04557 0.03259 0.00175" rpy="0 0 0"/>
      <geometry><box size="0.18803 0.24401 0.1155"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_3">
      <origin xyz="0.04557 0.03259 0.00175" rpy="0 0 0"/>
      <geometry><box size="0.18803 0.24401 0.1155"/></geometry>
    </collision>
  </link>
  <joint name="joint_4" type="revolute">
    <origin xyz="0.07 0.302 1.8492166667125033e-17" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" velocity="5.58" effort="0.5"/>
  </joint>
  <link name="link_4">
    <visual name="joint_4_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.044" length="0.106"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.007 0.00047 -0.05666" rpy="0 0 0"/>
      <geometry><box size="0.10591 0.12694 0.19348"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_4">
      <origin xyz="0.007 0.00047 -0.05666" rpy="0 0 0"/>
      <geometry><box size="0.10591 0.12694 0.19348"/></geometry>
    </collision>
  </link>
  <joint name="joint_5" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="5.58" effort="0.5"/>
  </joint>
  <link name="link_5">
    <visual name="joint_5_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.034" length="0.082"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 6e-5 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.13189 0.06962"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_5">
      <origin xyz="0 6e-5 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.13189 0.06962"/></geometry>
    </collision>
  </link>
  <joint name="joint_6" type="revolute">
    <origin xyz="0 0.072 4.408728476930471e-18" rpy="1.5707963267948966 1.2246467991473532e-16 3.141592653589793"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="7.33" effort="0.5"/>
  </joint>
  <link name="link_6">
    <visual name="joint_6_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.017" length="0.041"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0065" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03983 0.013"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_6">
      <origin xyz="0 0 -0.0065" rpy="0 0 0"/>
      <geometry><box size="0.04 0.03983 0.013"/></geometry>
    </collision>
  </link>
  <joint name="ee" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_6"/>
    <child link="ee_link"/>
  </joint>
  <link name="ee_link"/>
</robot>
