<?xml version="1.0"?>
<!-- A spherical joint built from three revolute joints, with two massless links between them. -->
<!-- warning[urdf::massless_link] -->
<!-- warning[urdf::massless_link] -->
<robot name="r">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="m1"/>
  <link name="m2"/>
  <joint name="x" type="revolute"><parent link="a"/><child link="m1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="y" type="revolute"><parent link="m1"/><child link="m2"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="z" type="revolute"><parent link="m2"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
