<?xml version="1.0"?>
<!-- A camera link with a token inertia (principal moments 3e-6, 0, 0) welded to a real head: -->
<!-- the dynamics sees only the lumped body, which is a real one. -->
<!-- warning[urdf::lumped_inertia] -->
<robot name="r">
  <link name="torso"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="head"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="camera"><inertial><mass value="0.001"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="3e-6"/></inertial></link>
  <joint name="neck" type="revolute"><parent link="torso"/><child link="head"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="camera_mount" type="fixed"><parent link="head"/><child link="camera"/><origin xyz="0.1 0 0"/></joint>
</robot>
