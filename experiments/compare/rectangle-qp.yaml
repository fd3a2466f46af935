# Controller comparison (`make compare`): qp on the paper's rectangle, default iiwa14 and scene,
# Ts = 1 ms, d_min = 0.02 m (the avoidance controllers keep clear of it), start at home.
# Run by hand:  baornn run --config experiments/compare/rectangle-qp.yaml
traj: rectangle
controller: qp
dmin: 0.02
