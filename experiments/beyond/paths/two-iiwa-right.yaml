# The right iiwa's path in the two-iiwa world (experiments/beyond/two-iiwa.yaml), world frame
# (the left robot's base at the origin): the left path's circle moved 16 cm along +x and
# 4 cm along +y (0.46 m from the right robot's base), 47.2° ahead of it; the hands meet once,
# at t = 25 s (see two-iiwa-left.yaml). Each hand stays on its own side of the other's plane.
# Units: metres and seconds.
type: circle
name: two-iiwa-right
center: [0.08, 0.64, 0.5]
axis_a: [1.0, 0.0, 0.0]
axis_b: [0.0, 0.0, 1.0]
radius: 0.2
duration: 50.0
phase: -1.1592794807274085
