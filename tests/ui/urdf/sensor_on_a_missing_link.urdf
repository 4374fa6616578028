<?xml version="1.0"?>
<!-- A force/torque sensor whose Gazebo tag names a link the robot does not have (a typo). -->
<!-- warning[urdf::sensor_frame] -->
<robot name="r">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="l_ankle_ft"/>
  <joint name="l_ankle_ft_joint" type="fixed"><parent link="base"/><child link="l_ankle_ft"/></joint>
  <gazebo reference="l_ankle_sensor">
    <sensor name="l_ankle_ft" type="force_torque"/>
  </gazebo>
</robot>
