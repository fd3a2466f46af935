# Reference world: the paper's circle in the default scene (one rock), BAORNN defaults.
# The mean control step of every other world of `make beyond` is compared with this run's.
# Run by hand:
#   baornn run --config experiments/beyond/default-circle.yaml --out results/beyond/default-circle.mcap
# (`make beyond` runs every file here). Defaults: iiwa14, Ts = 1 ms, c1 = 0.002, c2 = 2,
# beta = 1, start at home.
traj: circle
lambda: 0.005
dmin: 0.02
dmin_constraint: true
duration: 30
seed: 0
