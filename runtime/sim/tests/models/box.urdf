<?xml version="1.0"?>
<!-- A 1 kg cube of 0.2 m side with uniform density, for the simulator's contact tests. -->
<robot name="box">
  <link name="box">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <!-- m (a^2 + b^2) / 12 = 1 * (0.04 + 0.04) / 12 -->
      <inertia ixx="0.0066666666666666671" ixy="0" ixz="0" iyy="0.0066666666666666671" iyz="0" izz="0.0066666666666666671"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
    </collision>
  </link>
</robot>
