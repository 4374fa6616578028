<?xml version="1.0"?>
<!-- Two uniform 1 kg rods of 1 m hanging from a fixed base, both swinging about y, for the
     simulator's free-motion tests. Rod inertia about its centre: m l^2 / 12 = 1/12 across the
     rod, 1e-4 along it. -->
<robot name="double_pendulum">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.083333333333333329" ixy="0" ixz="0" iyy="0.083333333333333329" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.083333333333333329" ixy="0" ixz="0" iyy="0.083333333333333329" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 0 -1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
