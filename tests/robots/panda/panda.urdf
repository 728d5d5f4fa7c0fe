<?xml version="1.0"?>
<!-- Franka Emika Panda: Franka's published kinematics and joint limits; simple
     collision shapes of reachlab's own. Written by tests/robots/generate.py. -->
<robot name="panda">
  <link name="panda_link0">
    <collision><origin xyz="-0.04 0 0.05" rpy="0 0 0"/><geometry><box size="0.23 0.2 0.1"/></geometry></collision>
    <visual><origin xyz="-0.04 0 0.05" rpy="0 0 0"/><geometry><box size="0.23 0.2 0.1"/></geometry></visual>
  </link>
  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <parent link="panda_link0"/><child link="panda_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link1">
    <collision><origin xyz="0 0 -0.1915" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.283"/></geometry></collision>
    <visual><origin xyz="0 0 -0.1915" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.283"/></geometry></visual>
  </link>
  <joint name="panda_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link1"/><child link="panda_link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link2">
    <collision><origin xyz="0 -0.0675 0" rpy="1.5707963267948966 0 0"/><geometry><capsule radius="0.06" length="0.12"/></geometry></collision>
    <visual><origin xyz="0 -0.0675 0" rpy="1.5707963267948966 0 0"/><geometry><capsule radius="0.06" length="0.12"/></geometry></visual>
  </link>
  <joint name="panda_joint3" type="revolute">
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link2"/><child link="panda_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link3">
    <collision><origin xyz="0.04 0.03 -0.07" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
    <visual><origin xyz="0.04 0.03 -0.07" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></visual>
  </link>
  <joint name="panda_joint4" type="revolute">
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link3"/><child link="panda_link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link4">
    <collision><origin xyz="-0.04 0.06 0.0" rpy="1.5707963267948966 0 0"/><geometry><capsule radius="0.06" length="0.1"/></geometry></collision>
    <visual><origin xyz="-0.04 0.06 0.0" rpy="1.5707963267948966 0 0"/><geometry><capsule radius="0.06" length="0.1"/></geometry></visual>
  </link>
  <joint name="panda_joint5" type="revolute">
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link4"/><child link="panda_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link5">
    <collision><origin xyz="0 0.04 -0.17" rpy="0 0 0"/><geometry><cylinder radius="0.055" length="0.22"/></geometry></collision>
    <visual><origin xyz="0 0.04 -0.17" rpy="0 0 0"/><geometry><cylinder radius="0.055" length="0.22"/></geometry></visual>
    <collision><origin xyz="0 0.08 -0.03" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <visual><origin xyz="0 0.08 -0.03" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="panda_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link5"/><child link="panda_link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link6">
    <collision><origin xyz="0.04 0 0" rpy="0 0 0"/><geometry><box size="0.14 0.1 0.1"/></geometry></collision>
    <visual><origin xyz="0.04 0 0" rpy="0 0 0"/><geometry><box size="0.14 0.1 0.1"/></geometry></visual>
  </link>
  <joint name="panda_joint7" type="revolute">
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link6"/><child link="panda_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link7">
    <collision><origin xyz="0 0 0.08" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.05"/></geometry></collision>
    <visual><origin xyz="0 0 0.08" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.05"/></geometry></visual>
  </link>
  <joint name="panda_joint8" type="fixed"><origin xyz="0 0 0.107" rpy="0 0 0"/>
    <parent link="panda_link7"/><child link="panda_link8"/></joint>
  <link name="panda_link8">
  </link>
  <joint name="panda_hand_joint" type="fixed"><origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
    <parent link="panda_link8"/><child link="panda_hand"/></joint>
  <link name="panda_hand">
    <collision><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.05 0.2 0.08"/></geometry></collision>
    <visual><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.05 0.2 0.08"/></geometry></visual>
  </link>
  <joint name="panda_hand_tcp_joint" type="fixed"><origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="panda_hand"/><child link="panda_hand_tcp"/></joint>
  <link name="panda_hand_tcp">
  </link>
  <joint name="panda_finger_joint1" type="prismatic"><origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/><child link="panda_leftfinger"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="100"/></joint>
  <link name="panda_leftfinger">
    <collision><origin xyz="0 0.01 0.03" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.05"/></geometry></collision>
    <visual><origin xyz="0 0.01 0.03" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.05"/></geometry></visual>
  </link>
  <joint name="panda_finger_joint2" type="prismatic"><origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/><child link="panda_rightfinger"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="100"/>
    <mimic joint="panda_finger_joint1"/></joint>
  <link name="panda_rightfinger">
    <collision><origin xyz="0 -0.01 0.03" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.05"/></geometry></collision>
    <visual><origin xyz="0 -0.01 0.03" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.05"/></geometry></visual>
  </link>
</robot>
