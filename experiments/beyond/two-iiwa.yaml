# Claim 5: two iiwa 14s on bases 1.1 m apart, facing each other, each tracking the paper's
# circle as it sees it from its own base, the right one half a turn behind: the circles lie
# in parallel planes 0.1 m apart, overlap seen along y, and the hands meet twice per turn.
# BAORNN keeps the arms (and the rock) beyond d_min.
#   baornn run --config experiments/beyond/two-iiwa.yaml --out results/beyond/two-iiwa.mcap
traj: circle
lambda: 0.005
dmin: 0.02
robots:
  - name: left
  - name: right
    base: {position: [0, 1.1, 0], rpy: [0, 0, 3.141592653589793]}
tasks:
  - {ee_link: left/flange, traj: circle}
  - {ee_link: right/flange, traj: paths/two-iiwa-right.yaml}
