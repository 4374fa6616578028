<?xml version="1.0"?>
<!-- A revolute joint whose `<dynamics>` gives a negative damping. -->
<!-- error[urdf::bad_dynamics] -->
<robot name="r">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="knee" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="0" upper="2.4" velocity="8" effort="100"/><dynamics damping="-0.5" friction="0.1"/></joint>
</robot>
