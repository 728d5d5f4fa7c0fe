<?xml version="1.0"?>
<!-- Universal Robots UR3: written by reachlab (`cargo xtask robots`) from the kinematic numbers of the
     paper's robot model (modified DH, RoLE joint limits, OBB colliders). Joint frames are the
     modified-DH frames; collision boxes are the paper's OBBs in the frame each belongs to;
     visual geometry is reachlab's own (boxes and cylinders, no vendor meshes). -->
<robot name="ur3">
  <material name="link"><color rgba="0.78 0.80 0.83 1"/></material>
  <material name="joint"><color rgba="0.20 0.45 0.70 1"/></material>
  <material name="base"><color rgba="0.30 0.31 0.33 1"/></material>
  <link name="world">
  </link>
  <joint name="world_to_base" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/>
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <link name="base_link">
    <visual>
      <origin xyz="0 -1e-5 0.04302" rpy="0 0 0"/>
      <geometry><box size="0.12807 0.12802 0.08605"/></geometry>
      <material name="base"/>
    </visual>
    <collision name="Base">
      <origin xyz="0 -1e-5 0.04302" rpy="0 0 0"/>
      <geometry><box size="0.12807 0.12802 0.08605"/></geometry>
    </collision>
  </link>
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.1519" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.14" effort="56.0"/>
  </joint>
  <link name="link_1">
    <visual name="joint_1_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.038" length="0.091"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.00014 -0.00405 -0.00439" rpy="0 0 0"/>
      <geometry><box size="0.09099 0.0999 0.12292"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_1">
      <origin xyz="0.00014 -0.00405 -0.00439" rpy="0 0 0"/>
      <geometry><box size="0.09099 0.0999 0.12292"/></geometry>
    </collision>
  </link>
  <joint name="joint_2" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.14" effort="56.0"/>
  </joint>
  <link name="link_2">
    <visual name="joint_2_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.038" length="0.091"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="-0.11826 -0.00013 0.11553" rpy="0 0 0"/>
      <geometry><box size="0.32829 0.09098 0.12305"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_2">
      <origin xyz="-0.11826 -0.00013 0.11553" rpy="0 0 0"/>
      <geometry><box size="0.32829 0.09098 0.12305"/></geometry>
    </collision>
  </link>
  <joint name="joint_3" type="revolute">
    <origin xyz="-0.24365 0 0" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.14" effort="28.0"/>
  </joint>
  <link name="link_3">
    <visual name="joint_3_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.032" length="0.077"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="-0.10402 -1e-5 0.02942" rpy="0 0 0"/>
      <geometry><box size="0.28304 0.07503 0.09708"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_3">
      <origin xyz="-0.10402 -1e-5 0.02942" rpy="0 0 0"/>
      <geometry><box size="0.28304 0.07503 0.09708"/></geometry>
    </collision>
  </link>
  <joint name="joint_4" type="revolute">
    <origin xyz="-0.21325 0 0.11235" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="6.28" effort="12.0"/>
  </joint>
  <link name="link_4">
    <visual name="joint_4_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.027" length="0.065"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="1e-5 0.00078 -0.0061" rpy="0 0 0"/>
      <geometry><box size="0.06444 0.09067 0.07681"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_4">
      <origin xyz="1e-5 0.00078 -0.0061" rpy="0 0 0"/>
      <geometry><box size="0.06444 0.09067 0.07681"/></geometry>
    </collision>
  </link>
  <joint name="joint_5" type="revolute">
    <origin xyz="0 -0.08535 5.2261802153613295e-18" rpy="1.5707963267948966 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="6.28" effort="12.0"/>
  </joint>
  <link name="link_5">
    <visual name="joint_5_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.027" length="0.065"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 -0.00176 -0.0061" rpy="0 0 0"/>
      <geometry><box size="0.06443 0.08872 0.0768"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_5">
      <origin xyz="0 -0.00176 -0.0061" rpy="0 0 0"/>
      <geometry><box size="0.06443 0.08872 0.0768"/></geometry>
    </collision>
  </link>
  <joint name="joint_6" type="revolute">
    <origin xyz="0 0.0819 5.014928642508411e-18" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="6.28" effort="12.0"/>
  </joint>
  <link name="link_6">
    <visual name="joint_6_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.026" length="0.062"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="7e-5 -0.00326 -0.01962" rpy="0 0 0"/>
      <geometry><box size="0.06298 0.06961 0.03936"/></geometry>
      <material name="link"/>
    </visual>
    <collision name="Joint_6">
      <origin xyz="7e-5 -0.00326 -0.01962" rpy="0 0 0"/>
      <geometry><box size="0.06298 0.06961 0.03936"/></geometry>
    </collision>
  </link>
  <joint name="ee" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_6"/>
    <child link="ee_link"/>
  </joint>
  <link name="ee_link"/>
</robot>
