# Claim 2: a path through an arch's opening (paths/through-arch.yaml) with the arch as one
# convex hull (scenes/arch-hull.yaml): the hull fills the opening and blocks the path.
#   baornn run --config experiments/beyond/arch-hull.yaml --out results/beyond/arch-hull.mcap
traj: paths/through-arch.yaml
scene: scenes/arch-hull.yaml
lambda: 0.005
dmin: 0.02
dmin_constraint: true
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
