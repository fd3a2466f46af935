<?xml version="1.0"?>
<robot name="dual_iiwa">
  <link name="base">
    <visual><origin xyz="0 0 0.25"/><geometry><box size="0.3 0.3 0.5"/></geometry></visual>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.3 0.3 0.5"/></geometry></collision>
  </link>
  <link name="torso">
    <visual><origin xyz="0 0 0.25"/><geometry><box size="0.25 0.36 0.5"/></geometry></visual>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.25 0.36 0.5"/></geometry></collision>
  </link>
  <joint name="waist" type="revolute">
    <parent link="base"/><child link="torso"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="300" velocity="1.0"/>
  </joint>

  <link name="left_link_0">
    <visual><geometry><mesh filename="../iiwa14/link_0.stl"/></geometry><material name="left_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_0.stl"/></geometry></collision>
  </link>
  <link name="left_link_1">
    <visual><geometry><mesh filename="../iiwa14/link_1.stl"/></geometry><material name="left_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_1.stl"/></geometry></collision>
  </link>
  <link name="left_link_2">
    <visual><geometry><mesh filename="../iiwa14/link_2.stl"/></geometry><material name="left_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_2.stl"/></geometry></collision>
  </link>
  <link name="left_link_3">
    <visual><geometry><mesh filename="../iiwa14/link_3.stl"/></geometry><material name="left_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_3.stl"/></geometry></collision>
  </link>
  <link name="left_link_4">
    <visual><geometry><mesh filename="../iiwa14/link_4.stl"/></geometry><material name="left_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_4.stl"/></geometry></collision>
  </link>
  <link name="left_link_5">
    <visual><geometry><mesh filename="../iiwa14/link_5.stl"/></geometry><material name="left_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_5.stl"/></geometry></collision>
  </link>
  <link name="left_link_6">
    <visual><geometry><mesh filename="../iiwa14/link_6.stl"/></geometry><material name="left_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_6.stl"/></geometry></collision>
  </link>
  <link name="left_link_7">
    <visual><geometry><mesh filename="../iiwa14/link_7.stl"/></geometry><material name="left_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_7.stl"/></geometry></collision>
  </link>
  <joint name="left_joint_1" type="revolute">
    <parent link="left_link_0"/>
    <child link="left_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="1.48352986419518" effort="320"/>
  </joint>
  <joint name="left_joint_2" type="revolute">
    <parent link="left_link_1"/>
    <child link="left_link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="1.48352986419518" effort="320"/>
  </joint>
  <joint name="left_joint_3" type="revolute">
    <parent link="left_link_2"/>
    <child link="left_link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="1.74532925199433" effort="176"/>
  </joint>
  <joint name="left_joint_4" type="revolute">
    <parent link="left_link_3"/>
    <child link="left_link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="1.30899693899575" effort="176"/>
  </joint>
  <joint name="left_joint_5" type="revolute">
    <parent link="left_link_4"/>
    <child link="left_link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="2.26892802759263" effort="110"/>
  </joint>
  <joint name="left_joint_6" type="revolute">
    <parent link="left_link_5"/>
    <child link="left_link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="2.35619449019234" effort="40"/>
  </joint>
  <joint name="left_joint_7" type="revolute">
    <parent link="left_link_6"/>
    <child link="left_link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099008" upper="3.05432619099008" velocity="2.35619449019234" effort="40"/>
  </joint>
  <link name="left_flange"/>
  <joint name="left_flange_joint" type="fixed">
    <parent link="left_link_7"/>
    <child link="left_flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <joint name="left_mount" type="fixed">
    <parent link="torso"/><child link="left_link_0"/>
    <origin xyz="0 0.18 0.4" rpy="-1.5707963267948966 0.7853981633974483 0"/>
  </joint>

  <link name="right_link_0">
    <visual><geometry><mesh filename="../iiwa14/link_0.stl"/></geometry><material name="right_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_0.stl"/></geometry></collision>
  </link>
  <link name="right_link_1">
    <visual><geometry><mesh filename="../iiwa14/link_1.stl"/></geometry><material name="right_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_1.stl"/></geometry></collision>
  </link>
  <link name="right_link_2">
    <visual><geometry><mesh filename="../iiwa14/link_2.stl"/></geometry><material name="right_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_2.stl"/></geometry></collision>
  </link>
  <link name="right_link_3">
    <visual><geometry><mesh filename="../iiwa14/link_3.stl"/></geometry><material name="right_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_3.stl"/></geometry></collision>
  </link>
  <link name="right_link_4">
    <visual><geometry><mesh filename="../iiwa14/link_4.stl"/></geometry><material name="right_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_4.stl"/></geometry></collision>
  </link>
  <link name="right_link_5">
    <visual><geometry><mesh filename="../iiwa14/link_5.stl"/></geometry><material name="right_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_5.stl"/></geometry></collision>
  </link>
  <link name="right_link_6">
    <visual><geometry><mesh filename="../iiwa14/link_6.stl"/></geometry><material name="right_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_6.stl"/></geometry></collision>
  </link>
  <link name="right_link_7">
    <visual><geometry><mesh filename="../iiwa14/link_7.stl"/></geometry><material name="right_grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="../iiwa14/link_7.stl"/></geometry></collision>
  </link>
  <joint name="right_joint_1" type="revolute">
    <parent link="right_link_0"/>
    <child link="right_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="1.48352986419518" effort="320"/>
  </joint>
  <joint name="right_joint_2" type="revolute">
    <parent link="right_link_1"/>
    <child link="right_link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="1.48352986419518" effort="320"/>
  </joint>
  <joint name="right_joint_3" type="revolute">
    <parent link="right_link_2"/>
    <child link="right_link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="1.74532925199433" effort="176"/>
  </joint>
  <joint name="right_joint_4" type="revolute">
    <parent link="right_link_3"/>
    <child link="right_link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="1.30899693899575" effort="176"/>
  </joint>
  <joint name="right_joint_5" type="revolute">
    <parent link="right_link_4"/>
    <child link="right_link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="2.26892802759263" effort="110"/>
  </joint>
  <joint name="right_joint_6" type="revolute">
    <parent link="right_link_5"/>
    <child link="right_link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="2.35619449019234" effort="40"/>
  </joint>
  <joint name="right_joint_7" type="revolute">
    <parent link="right_link_6"/>
    <child link="right_link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099008" upper="3.05432619099008" velocity="2.35619449019234" effort="40"/>
  </joint>
  <link name="right_flange"/>
  <joint name="right_flange_joint" type="fixed">
    <parent link="right_link_7"/>
    <child link="right_flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <joint name="right_mount" type="fixed">
    <parent link="torso"/><child link="right_link_0"/>
    <origin xyz="0 -0.18 0.4" rpy="1.5707963267948966 0.7853981633974483 0"/>
  </joint>
</robot>
