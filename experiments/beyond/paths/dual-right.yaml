# The right hand's path of the dual-arm robot (meshes/dual_iiwa/dual_iiwa.urdf): a circle of
# radius 0.15 m in front of the torso, in a plane parallel to the x-z plane.
# Units: metres (world frame, the pedestal at the origin) and seconds.
type: circle
name: dual-right
center: [0.55, -0.45, 0.85]
axis_a: [1.0, 0.0, 0.0]
axis_b: [0.0, 0.0, 1.0]
radius: 0.15
duration: 60.0
