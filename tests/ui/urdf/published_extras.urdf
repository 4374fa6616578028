<?xml version="1.0"?>
<!-- What published descriptions carry beside the dynamics: a material with a texture without a
     filename, top-level materials, `<gazebo>` and `<transmission>` blocks and unknown elements.
     None of them stops the load. The zero range of `k`, as CAD exporters write it, is taken as
     no position limit. -->
<!-- warning[urdf::zero_range] -->
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/><texture/></material>
  <link name="a">
    <inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <visual>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="skin"><texture/></material>
    </visual>
    <sensor_hint kind="imu"/>
  </link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
    <dynamics damping="0.1" friction="0.05"/>
    <safety_controller soft_lower_limit="-0.9" soft_upper_limit="0.9" k_position="10" k_velocity="1"/>
  </joint>
  <link name="c"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="k" type="revolute">
    <parent link="b"/><child link="c"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0" velocity="1" effort="1"/>
  </joint>
  <gazebo reference="a"><material>Gazebo/Grey</material><selfCollide>true</selfCollide></gazebo>
  <transmission name="j_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="j_motor"><mechanicalReduction>100</mechanicalReduction></actuator>
  </transmission>
  <ros2_control name="hw" type="system"/>
</robot>
