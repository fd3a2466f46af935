# Motions a real arm can execute (claim 5), without: the default circle with the joint
# velocity limits off (the paper's setting). Compared with default-circle (limits on, the
# default) and limits-accel. Run by hand:
#   baornn run --config experiments/beyond/limits-off.yaml --out results/beyond/limits-off.mcap
traj: circle
lambda: 0.005
dmin: 0.02
dmin_constraint: true
duration: 30
seed: 0
velocity_limits: false
