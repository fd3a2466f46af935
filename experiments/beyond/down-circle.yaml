# The paper's circle with the tool pointing down (trajectories/circle-down.yaml: the
# end-effector frame at rpy [pi, 0, 0] all the way), default scene (the rock), BAORNN with the
# orientation term (default weight 0.2 m/rad), from home (tool up: the hand turns 180 degrees
# first). Run by hand:
#   baornn run --config experiments/beyond/down-circle.yaml --out results/beyond/down-circle.mcap
traj: circle-down
lambda: 0.005
dmin: 0.02
dmin_constraint: true
duration: 30
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
