<?xml version="1.0"?>
<!-- An 11-link serial arm (10 revolute joints, alternating z/y axes) with package:// OBJ meshes:
     the many-link world of the engine tests and `make bench`. Written by hand-run script; edit freely. -->
<robot name="snake11">
  <link name="link0">
    <collision><origin xyz="0 0 0.04"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.16 0.16 0.08"/></geometry></collision>
  </link>
  <link name="link1">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
  </link>
  <link name="link2">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
  </link>
  <link name="link3">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
    <collision><origin xyz="0 0 0.120"/><geometry><mesh filename="package://mypkg/meshes/tetra.obj" scale="0.04"/></geometry></collision>
  </link>
  <link name="link4">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
  </link>
  <link name="link5">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
  </link>
  <link name="link6">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
    <collision><origin xyz="0 0 0.120"/><geometry><mesh filename="package://mypkg/meshes/tetra.obj" scale="0.04"/></geometry></collision>
  </link>
  <link name="link7">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
  </link>
  <link name="link8">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
  </link>
  <link name="link9">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
    <collision><origin xyz="0 0 0.120"/><geometry><mesh filename="package://mypkg/meshes/tetra.obj" scale="0.04"/></geometry></collision>
  </link>
  <link name="link10">
    <collision><origin xyz="0 0 0.060"/><geometry><mesh filename="package://mypkg/meshes/cube.obj" scale="0.05 0.05 0.108"/></geometry></collision>
  </link>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="link0"/><child link="link1"/>
    <origin xyz="0 0 0.080"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j8" type="revolute">
    <parent link="link7"/><child link="link8"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j9" type="revolute">
    <parent link="link8"/><child link="link9"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="j10" type="revolute">
    <parent link="link9"/><child link="link10"/>
    <origin xyz="0 0 0.120"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="2" effort="10"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link10"/><child link="tool"/>
    <origin xyz="0 0 0.120"/>
  </joint>
</robot>
