<?xml version="1.0"?>
<!-- A link with a negative mass. -->
<!-- error[urdf::negative_mass] -->
<robot name="r">
  <link name="a"><inertial><mass value="-2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>
