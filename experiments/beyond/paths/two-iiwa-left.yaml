# The left iiwa's path in the two-iiwa world (experiments/beyond/two-iiwa.yaml), world frame
# (the left robot's base at the origin): the paper's circle (r = 0.2 m, 50 s, in the plane
# y = 0.6) moved 8 cm along -x. Its partner (two-iiwa-right.yaml) is the same circle moved
# 8 cm along +x, in the plane y = 0.64, 47.2° ahead: the circles overlap in a lens seen
# along y, and the hands, one behind the other in the same sense, meet once, at t = 25 s
# (phases -pi/2 -+ asin(0.4): the hands' offset then is exactly the centres' 16 cm).
# Units: metres and seconds.
type: circle
name: two-iiwa-left
center: [-0.08, 0.6, 0.5]
axis_a: [1.0, 0.0, 0.0]
axis_b: [0.0, 0.0, 1.0]
radius: 0.2
duration: 50.0
phase: -1.9823131728623846
