<?xml version="1.0"?>
<robot name="iiwa14">
  <link name="link_0">
    <visual><geometry><mesh filename="link_0.stl"/></geometry><material name="grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="link_0.stl"/></geometry></collision>
  </link>
  <link name="link_1">
    <visual><geometry><mesh filename="link_1.stl"/></geometry><material name="grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="link_1.stl"/></geometry></collision>
  </link>
  <link name="link_2">
    <visual><geometry><mesh filename="link_2.stl"/></geometry><material name="grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="link_2.stl"/></geometry></collision>
  </link>
  <link name="link_3">
    <visual><geometry><mesh filename="link_3.stl"/></geometry><material name="grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="link_3.stl"/></geometry></collision>
  </link>
  <link name="link_4">
    <visual><geometry><mesh filename="link_4.stl"/></geometry><material name="grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="link_4.stl"/></geometry></collision>
  </link>
  <link name="link_5">
    <visual><geometry><mesh filename="link_5.stl"/></geometry><material name="grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="link_5.stl"/></geometry></collision>
  </link>
  <link name="link_6">
    <visual><geometry><mesh filename="link_6.stl"/></geometry><material name="grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="link_6.stl"/></geometry></collision>
  </link>
  <link name="link_7">
    <visual><geometry><mesh filename="link_7.stl"/></geometry><material name="grey"><color rgba="0.8 0.8 0.82 1"/></material></visual>
    <collision><geometry><mesh filename="link_7.stl"/></geometry></collision>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="link_0"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="1.48352986419518" effort="320"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="1.48352986419518" effort="320"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="1.74532925199433" effort="176"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="1.30899693899575" effort="176"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="2.26892802759263" effort="110"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="2.35619449019234" effort="40"/>
  </joint>
  <joint name="joint_7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099008" upper="3.05432619099008" velocity="2.35619449019234" effort="40"/>
  </joint>
  <link name="flange"/>
  <joint name="flange_joint" type="fixed">
    <parent link="link_7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
</robot>
