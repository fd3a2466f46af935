# Claim 4: the same fold with self-collision on: the 21 pairs of non-adjacent links are kept
# >= dself_min = 5 mm apart, so the hand stops above the base.
#   baornn run --config experiments/beyond/fold-self-collision.yaml --out results/beyond/fold-self-collision.mcap
traj: paths/fold.yaml
scene: scenes/empty.yaml
self_collision: true
dself_min: 0.005
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
