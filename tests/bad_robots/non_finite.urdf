<?xml version="1.0"?>
<robot name="non_finite">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <joint name="joint_1" type="revolute"><parent link="base_link"/><child link="link_1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="joint_2" type="revolute"><origin xyz="0.1 NaN 0" rpy="0 0 0"/><parent link="link_1"/><child link="link_2"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
