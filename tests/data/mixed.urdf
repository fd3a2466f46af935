<?xml version="1.0"?>
<!-- Test tree: fixed joints (base, mid-chain, tip) with nonzero rpy, revolute with a
     non-unit skew axis, prismatic, continuous, an off-chain side branch, primitives. -->
<robot name="mixed">
  <link name="base">
    <collision><origin xyz="0 0 0.05" rpy="0 0 0.3"/><geometry><box size="0.3 0.2 0.1"/></geometry></collision>
  </link>
  <link name="mount"/>
  <link name="l1">
    <collision><origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
    <collision><origin xyz="0 0 0.4"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <link name="l2">
    <collision><geometry><box size="0.05 0.05 0.3"/></geometry></collision>
  </link>
  <link name="l2b"/>
  <link name="l3">
    <collision><origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision>
  </link>
  <link name="tip"/>
  <link name="side">
    <collision><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="mount_joint" type="fixed">
    <parent link="base"/><child link="mount"/>
    <origin xyz="0.1 -0.05 0.1" rpy="0.2 -0.4 0.9"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="mount"/><child link="l1"/>
    <origin xyz="0 0 0.05" rpy="0.3 0.1 -0.2"/>
    <axis xyz="0.3 -1 2"/>
    <limit lower="-2" upper="2" velocity="1.5" effort="10"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.02 0.03 0.45" rpy="-0.5 0.25 1.1"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-0.1" upper="0.3" velocity="0.2" effort="10"/>
  </joint>
  <joint name="j2_fixed" type="fixed">
    <parent link="l2"/><child link="l2b"/>
    <origin xyz="0 0.1 0.15" rpy="1.0 0.2 -0.7"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="l2b"/><child link="l3"/>
    <origin xyz="0.05 0 0.02" rpy="0 0.6 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l3"/><child link="tip"/>
    <origin xyz="0.2 0.01 0" rpy="0.4 0.3 0.2"/>
  </joint>
  <joint name="side_joint" type="revolute">
    <parent link="l1"/><child link="side"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
