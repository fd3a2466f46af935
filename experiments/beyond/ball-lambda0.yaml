# Claim 1, contrast: the same moving ball with avoidance off (Lambda = 0, d_min not
# enforced): the arm tracks the circle and the ball runs into it.
#   baornn run --config experiments/beyond/ball-lambda0.yaml --out results/beyond/ball-lambda0.mcap
traj: circle
scene: scenes/moving-ball.yaml
lambda: 0
dmin: 0.02
dmin_constraint: false
duration: 30
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
