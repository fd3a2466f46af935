# Controller comparison (`make compare`): jmpi on the paper's circle, default iiwa14 and scene,
# Ts = 1 ms, d_min = 0.02 m (the avoidance controllers keep clear of it), start at home.
# Run by hand:  baornn run --config experiments/compare/circle-jmpi.yaml
traj: circle
controller: jmpi
dmin: 0.02
