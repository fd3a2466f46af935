# Controller comparison (`make compare`): qp on the paper's circle with the tool held down
# (circle-down: a constant orientation, a 6-D task), default iiwa14 and scene,
# Ts = 1 ms, d_min = 0.02 m (the avoidance controllers keep clear of it), start at home.
# Run by hand:  baornn run --config experiments/compare/circle-down-qp.yaml
traj: circle-down
controller: qp
dmin: 0.02
