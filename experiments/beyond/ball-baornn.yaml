# Claim 1: a ball crossing the circle's plane (scenes/moving-ball.yaml) while the arm tracks
# the circle; BAORNN (Lambda = 0.005, d_min = 0.02 m enforced) keeps d_min from the ball.
#   baornn run --config experiments/beyond/ball-baornn.yaml --out results/beyond/ball-baornn.mcap
traj: circle
scene: scenes/moving-ball.yaml
lambda: 0.005
dmin: 0.02
dmin_constraint: true
duration: 30
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
