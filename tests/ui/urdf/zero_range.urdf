<?xml version="1.0"?>
<!-- A prismatic joint whose `lower` and `upper` are both absent, so both 0. -->
<!-- warning[urdf::zero_range] -->
<robot name="r">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j" type="prismatic"><parent link="a"/><child link="b"/><limit velocity="1" effort="1"/></joint>
</robot>
