# Claim 5: two iiwa 14s on bases 1.1 m apart, facing each other, each on a circle of the
# paper's size (paths/two-iiwa-left.yaml, two-iiwa-right.yaml): the circles overlap in a lens,
# each hand on its own side of the other's plane (4 cm apart), the hands in the same sense
# one behind the other, meeting once (t = 25 s). BAORNN keeps the arms (and the rock) beyond
# d_min; each path is tracked outside the window where the arms would come close.
#   baornn run --config experiments/beyond/two-iiwa.yaml --out results/beyond/two-iiwa.mcap
traj: circle
lambda: 0.005
dmin: 0.02
robots:
  - name: left
  - name: right
    base: {position: [0, 1.1, 0], rpy: [0, 0, 3.141592653589793]}
tasks:
  - {ee_link: left/flange, traj: paths/two-iiwa-left.yaml}
  - {ee_link: right/flange, traj: paths/two-iiwa-right.yaml}
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
