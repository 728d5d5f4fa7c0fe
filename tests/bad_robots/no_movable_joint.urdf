<?xml version="1.0"?>
<robot name="no_movable_joint">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <joint name="a" type="fixed"><parent link="base_link"/><child link="link_1"/></joint>
  <joint name="b" type="fixed"><parent link="link_1"/><child link="link_2"/></joint>
</robot>
