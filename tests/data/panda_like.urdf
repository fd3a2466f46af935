<?xml version="1.0"?>
<!-- A Franka-Panda-like gripper arm (test fixture; the Panda's joint frames and limits, about
     0.86 m reach from the shoulder): 7 revolute joints, joint 4 limited to [-3.0718, -0.0698]
     rad (0 lies outside its limits), a fixed flange and hand with a tool frame (panda_hand_tcp),
     two prismatic finger joints (the second mimics the first). Collision geometry: primitives,
     and a package://mypkg mesh for the hand (resolved next to this file). -->
<robot name="panda_like">
  <link name="panda_link0">
    <collision><origin xyz="-0.04 0 0.06"/><geometry><box size="0.22 0.16 0.12"/></geometry></collision>
  </link>
  <link name="panda_link1">
    <collision><origin xyz="0 0 -0.17"/><geometry><cylinder radius="0.06" length="0.22"/></geometry></collision>
  </link>
  <link name="panda_link2">
    <collision><origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.06" length="0.2"/></geometry></collision>
  </link>
  <link name="panda_link3">
    <collision><origin xyz="0 0 -0.07"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <link name="panda_link4">
    <collision><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <link name="panda_link5">
    <collision><origin xyz="0 0.04 -0.2"/><geometry><cylinder radius="0.055" length="0.28"/></geometry></collision>
  </link>
  <link name="panda_link6">
    <collision><origin xyz="0.04 0 0"/><geometry><box size="0.16 0.1 0.1"/></geometry></collision>
  </link>
  <link name="panda_link7">
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="panda_link8"/>
  <link name="panda_hand">
    <collision><origin xyz="0 0 0.035"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.2 0.07"/></geometry></collision>
  </link>
  <link name="panda_hand_tcp"/>
  <link name="panda_leftfinger">
    <collision><origin xyz="0 0.01 0.025"/><geometry><box size="0.02 0.02 0.05"/></geometry></collision>
  </link>
  <link name="panda_rightfinger">
    <collision><origin xyz="0 -0.01 0.025"/><geometry><box size="0.02 0.02 0.05"/></geometry></collision>
  </link>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/><child link="panda_link1"/>
    <origin xyz="0 0 0.333"/><axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/><child link="panda_link2"/>
    <origin rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/><child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/><child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/><child link="panda_link6"/>
    <origin rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/><child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/><child link="panda_link8"/>
    <origin xyz="0 0 0.107"/>
  </joint>
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/><child link="panda_hand"/>
    <origin rpy="0 0 -0.7853981633974483"/>
  </joint>
  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/><child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034"/>
  </joint>
  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/><child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="100"/>
  </joint>
  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/><child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="100"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>
</robot>
