<?xml version="1.0"?>
<!-- ABB IRB 14000 (YuMi), left arm: written by reachlab (`cargo xtask robots`) from the kinematic numbers of the
     paper's robot model (modified DH, RoLE joint limits, OBB colliders). Joint frames are the
     modified-DH frames; collision boxes are the paper's OBBs in the frame each belongs to;
     visual geometry is reachlab's own (boxes and cylinders, no vendor meshes). -->
<robot name="abb_irb_14000_left">
  <material name="link"><color rgba="0.86 0.87 0.88 1"/></material>
  <material name="joint"><color rgba="0.95 0.75 0.10 1"/></material>
  <material name="base"><color rgba="0.30 0.31 0.33 1"/></material>
  <link name="world">
    <visual>
      <origin xyz="-0.17702 0.00069 -0.0503" rpy="0 0 0"/>
      <geometry><box size="0.35605 0.3187 0.09939"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base_ID_1">
      <origin xyz="-0.17702 0.00069 -0.0503" rpy="0 0 0"/>
      <geometry><box size="0.35605 0.3187 0.09939"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.07988 -0.14999 0.04014" rpy="0 0 0"/>
      <geometry><box size="0.42757 0.09972 0.07875"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base_ID_2">
      <origin xyz="-0.07988 -0.14999 0.04014" rpy="0 0 0"/>
      <geometry><box size="0.42757 0.09972 0.07875"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.07987 0.14999 0.04014" rpy="0 0 0"/>
      <geometry><box size="0.42758 0.09976 0.07875"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base_ID_3">
      <origin xyz="-0.07987 0.14999 0.04014" rpy="0 0 0"/>
      <geometry><box size="0.42758 0.09976 0.07875"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.24378 -2e-5 0.1898" rpy="0 0 0"/>
      <geometry><box size="0.23212 0.22006 0.22057"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base_ID_4">
      <origin xyz="-0.24378 -2e-5 0.1898" rpy="0 0 0"/>
      <geometry><box size="0.23212 0.22006 0.22057"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.21577 1e-5 0.38543" rpy="0 0 0"/>
      <geometry><box size="0.29054 0.25038 0.17085"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base_ID_5">
      <origin xyz="-0.21577 1e-5 0.38543" rpy="0 0 0"/>
      <geometry><box size="0.29054 0.25038 0.17085"/></geometry>
    </collision>
  </link>
  <joint name="world_to_base" type="fixed">
    <origin xyz="0.0536 0.0725 0.4149" rpy="-0.9781058364889867 0.571602558910373 -0.8235639190396402"/>
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.002 0.002 0.002"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.002 0.002 0.002"/></geometry>
    </collision>
  </link>
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.9408797896104453" upper="2.9408797896104453" velocity="1.0" effort="0"/>
  </joint>
  <link name="link_1">
    <visual name="joint_1_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.059" length="0.142"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="-0.00867 0.0078 -0.04144" rpy="0 0 0"/>
      <geometry><box size="0.14013 0.14044 0.18074"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_1">
      <origin xyz="-0.00867 0.0078 -0.04144" rpy="0 0 0"/>
      <geometry><box size="0.14013 0.14044 0.18074"/></geometry>
    </collision>
  </link>
  <joint name="joint_2" type="revolute">
    <origin xyz="-0.03 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.504547476611863" upper="0.7592182246175333" velocity="1.0" effort="0"/>
  </joint>
  <link name="link_2">
    <visual name="joint_2_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.056" length="0.134"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.01831 -0.06249 -0.01221" rpy="0 0 0"/>
      <geometry><box size="0.13314 0.22109 0.13158"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_2">
      <origin xyz="0.01831 -0.06249 -0.01221" rpy="0 0 0"/>
      <geometry><box size="0.13314 0.22109 0.13158"/></geometry>
    </collision>
  </link>
  <joint name="joint_7" type="revolute">
    <origin xyz="0.03 -0.2515 1.5399933499277966e-17" rpy="1.5707963267948966 0 0"/>
    <parent link="link_2"/>
    <child link="link_7"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.9408797896104453" upper="2.9408797896104453" velocity="1.0" effort="0"/>
  </joint>
  <link name="link_7">
    <visual name="joint_7_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.053" length="0.127"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.02064 0.01583 -0.03952" rpy="0 0 0"/>
      <geometry><box size="0.13622 0.12657 0.17557"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_7">
      <origin xyz="0.02064 0.01583 -0.03952" rpy="0 0 0"/>
      <geometry><box size="0.13622 0.12657 0.17557"/></geometry>
    </collision>
  </link>
  <joint name="joint_3" type="revolute">
    <origin xyz="0.0405 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <parent link="link_7"/>
    <child link="link_3"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-2.155481626212997" upper="1.3962634015954636" velocity="1.0" effort="0"/>
  </joint>
  <link name="link_3">
    <visual name="joint_3_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.056" length="0.134"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.0187 0.05825 -0.01533" rpy="0 0 0"/>
      <geometry><box size="0.13341 0.21283 0.12563"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_3">
      <origin xyz="0.0187 0.05825 -0.01533" rpy="0 0 0"/>
      <geometry><box size="0.13341 0.21283 0.12563"/></geometry>
    </collision>
  </link>
  <joint name="joint_4" type="revolute">
    <origin xyz="0.0405 0.265 1.622657008870243e-17" rpy="1.5707963267948966 1.2246467991473532e-16 3.141592653589793"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-5.061454830783556" upper="5.061454830783556" velocity="1.0" effort="0"/>
  </joint>
  <link name="link_4">
    <visual name="joint_4_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.101"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.00856 0.01428 -0.05104" rpy="0 0 0"/>
      <geometry><box size="0.10046 0.1118 0.16608"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_4">
      <origin xyz="0.00856 0.01428 -0.05104" rpy="0 0 0"/>
      <geometry><box size="0.10046 0.1118 0.16608"/></geometry>
    </collision>
  </link>
  <joint name="joint_5" type="revolute">
    <origin xyz="0.027 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-1.53588974175501" upper="2.4085543677521746" velocity="1.0" effort="0"/>
  </joint>
  <link name="link_5">
    <visual name="joint_5_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.101"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="-0.01735 0.0168 -0.01499" rpy="0 0 0"/>
      <geometry><box size="0.10141 0.09905 0.12565"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_5">
      <origin xyz="-0.01735 0.0168 -0.01499" rpy="0 0 0"/>
      <geometry><box size="0.10141 0.09905 0.12565"/></geometry>
    </collision>
  </link>
  <joint name="joint_6" type="revolute">
    <origin xyz="-0.027 -0.036 2.2043642384652355e-18" rpy="1.5707963267948966 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.9968039870670147" upper="3.9968039870670147" velocity="1.0" effort="0"/>
  </joint>
  <link name="link_6">
    <visual name="joint_6_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.026" length="0.062"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="-0.00017 -0.0002 -0.01621" rpy="0 0 0"/>
      <geometry><box size="0.06302 0.06302 0.04352"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_6">
      <origin xyz="-0.00017 -0.0002 -0.01621" rpy="0 0 0"/>
      <geometry><box size="0.06302 0.06302 0.04352"/></geometry>
    </collision>
  </link>
  <joint name="ee" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_6"/>
    <child link="ee_link"/>
  </joint>
  <link name="ee_link"/>
</robot>
