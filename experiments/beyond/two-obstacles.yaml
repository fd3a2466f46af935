# Claim 3: two obstacles at once (a sphere and a box, scenes/two-obstacles.yaml) around the
# circle; BAORNN keeps both at >= d_min and tracks the path.
#   baornn run --config experiments/beyond/two-obstacles.yaml --out results/beyond/two-obstacles.mcap
traj: circle
scene: scenes/two-obstacles.yaml
lambda: 0.005
dmin: 0.02
dmin_constraint: true
duration: 30
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
