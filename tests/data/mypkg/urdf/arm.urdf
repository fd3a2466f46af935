<?xml version="1.0"?>
<!-- Third-party style: package:// OBJ meshes with scale, ROS layout mypkg/urdf/. -->
<robot name="thirdparty_arm">
  <link name="world_base">
    <visual><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.2 0.2 0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <collision><origin xyz="0 0 0.25" rpy="0 0 0.7853981633974483"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.1 0.1 0.5"/></geometry></collision>
    <collision><origin xyz="0 0 0.5"/><geometry><mesh filename="package://mypkg/meshes/tetra.obj" scale="0.05"/></geometry></collision>
  </link>
  <link name="fore">
    <collision><origin xyz="0.2 0 0"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.4 0.06 0.06"/></geometry></collision>
  </link>
  <link name="hand"/>
  <joint name="shoulder" type="revolute">
    <parent link="world_base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.5" rpy="0 0.2 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="1"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.4 0 0"/>
  </joint>
</robot>
