<?xml version="1.0"?>
<!-- A mass that is not a number. -->
<!-- error[urdf::not_finite] -->
<robot name="r">
  <link name="a"><inertial><mass value="NaN"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>
