<?xml version="1.0"?>
<!-- A 3-dof planar arm (parallel vertical axes; the last joint continuous).
     Written by tests/robots/generate.py. -->
<robot name="planar3">
  <link name="base"><collision><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.1"/></geometry></collision></link>
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base"/><child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <link name="link_1"><collision><origin xyz="0.15 0 0.03" rpy="0 0 0"/><geometry><box size="0.3 0.05 0.03"/></geometry></collision></link>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.3 0 0.0" rpy="0 0 0"/>
    <parent link="link_1"/><child link="link_2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <link name="link_2"><collision><origin xyz="0.125 0 0.06" rpy="0 0 0"/><geometry><box size="0.25 0.05 0.03"/></geometry></collision></link>
  <joint name="joint_3" type="continuous">
    <origin xyz="0.25 0 0.0" rpy="0 0 0"/>
    <parent link="link_2"/><child link="link_3"/>
    <axis xyz="0 0 1"/>
    <limit velocity="2" effort="10"/>
  </joint>
  <link name="link_3"><collision><origin xyz="0.075 0 0.09" rpy="0 0 0"/><geometry><box size="0.15 0.05 0.03"/></geometry></collision></link>
  <joint name="tool_joint" type="fixed"><origin xyz="0.15 0 0" rpy="0 0 0"/>
    <parent link="link_3"/><child link="tool"/></joint>
  <link name="tool"/>
</robot>
