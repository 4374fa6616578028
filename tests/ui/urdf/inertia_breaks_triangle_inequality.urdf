<?xml version="1.0"?>
<!-- Principal moments 1, 1 and 3: 3 is more than 1 + 1. -->
<!-- error[urdf::invalid_inertia] -->
<robot name="r">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>
</robot>
