# Controller comparison (`make compare`): qp on the paper's circle, default iiwa14 and scene,
# Ts = 1 ms, d_min = 0.02 m (the avoidance controllers keep clear of it), start at home.
# Run by hand:  baornn run --config experiments/compare/circle-qp.yaml
traj: circle
controller: qp
dmin: 0.02
