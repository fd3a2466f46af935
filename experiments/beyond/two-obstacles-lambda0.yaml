# Claim 3, contrast: the two obstacles with avoidance off (Lambda = 0, d_min not enforced):
# the arm hits both, so both are in the way of the circle.
#   baornn run --config experiments/beyond/two-obstacles-lambda0.yaml --out results/beyond/two-obstacles-lambda0.mcap
traj: circle
scene: scenes/two-obstacles.yaml
lambda: 0
dmin: 0.02
dmin_constraint: false
duration: 30
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
