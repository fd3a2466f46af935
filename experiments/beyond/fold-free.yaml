# Claim 4: a path that folds the hand onto the robot's base (paths/fold.yaml), no obstacles,
# self-collision off: the flange (link_7) goes into the base (link_0).
#   baornn run --config experiments/beyond/fold-free.yaml --out results/beyond/fold-free.mcap
traj: paths/fold.yaml
scene: scenes/empty.yaml
self_collision: false
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
