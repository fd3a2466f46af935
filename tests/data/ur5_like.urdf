<?xml version="1.0"?>
<!-- A UR5-like arm (test fixture; the joint frames and limits of ROS-Industrial's ur5 description,
     about 0.85 m reach): 6 revolute joints limited to [-2 pi, 2 pi], a wrist_3_link with two
     fixed children (ee_link and the REP 199 flange tool0). Collision geometry: cylinders. -->
<robot name="ur5_like">
  <link name="base_link">
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.075" length="0.08"/></geometry></collision>
  </link>
  <link name="shoulder_link">
    <collision><geometry><cylinder radius="0.06" length="0.135"/></geometry></collision>
  </link>
  <link name="upper_arm_link">
    <collision><origin xyz="0 0 0.2125"/><geometry><cylinder radius="0.054" length="0.425"/></geometry></collision>
  </link>
  <link name="forearm_link">
    <collision><origin xyz="0 0 0.196"/><geometry><cylinder radius="0.04" length="0.392"/></geometry></collision>
  </link>
  <link name="wrist_1_link">
    <collision><origin xyz="0 0.093 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></collision>
  </link>
  <link name="wrist_2_link">
    <collision><origin xyz="0 0 0.09465"/><geometry><cylinder radius="0.04" length="0.09"/></geometry></collision>
  </link>
  <link name="wrist_3_link">
    <collision><origin xyz="0 0.07 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.04" length="0.03"/></geometry></collision>
  </link>
  <link name="ee_link"/>
  <link name="tool0"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.089159"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.15" effort="150"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.15" effort="150"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.15" effort="150"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.2" effort="28"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0.093 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.2" effort="28"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465"/><axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.2" effort="28"/>
  </joint>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="ee_link"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
</robot>
