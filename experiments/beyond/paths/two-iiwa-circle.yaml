# The circle each iiwa of the two-iiwa world tracks, in its own base frame: the paper's circle
# (radius 0.2 m, 50 s, plane x-z) 0.48 m in front of the base. The bases are 1.1 m apart
# facing each other, so the two circles lie in parallel planes 0.14 m apart and overlap when
# seen along y: the hands cross twice per turn (at the top and the bottom).
# Units: metres (the robot's base frame) and seconds.
type: circle
name: two-iiwa-circle
center: [0.0, 0.48, 0.5]
axis_a: [1.0, 0.0, 0.0]
axis_b: [0.0, 0.0, 1.0]
radius: 0.2
duration: 50.0
