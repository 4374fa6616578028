<?xml version="1.0"?>
<!--
  planar2: a 2-link planar arm written for the sot project, with a closed-form mass matrix.
  Both joints turn about z; each link is a uniform rod of length l along its x axis, so
  m = (1.0, 0.8) kg, l = (0.5, 0.4) m, centres at l/2 and izz = m (3 r^2 + l^2) / 12 with r = 0.02 m.
  The closed form is in runtime/model/tests/planar2_closed_form.rs.
-->
<robot name="planar2">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" velocity="5" effort="20"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0209333333333333" iyz="0" izz="0.0209333333333333"/>
    </inertial>
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.5"/></geometry>
    </collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" velocity="5" effort="10"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.01074666666666667" iyz="0" izz="0.01074666666666667"/>
    </inertial>
    <collision>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
    </collision>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="fore"/>
    <child link="tip"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
