<?xml version="1.0"?>
<!-- A revolute joint whose lower limit is above its upper limit. -->
<!-- error[urdf::inverted_limit] -->
<robot name="r">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="knee" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="2.4" upper="0" velocity="8" effort="100"/></joint>
</robot>
