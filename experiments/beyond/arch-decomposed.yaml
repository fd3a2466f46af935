# Claim 2: the same path with the arch decomposed into convex parts (CoACD,
# scenes/arch-decomposed.yaml, `decompose: true`): the opening is free and the path tracked.
#   baornn run --config experiments/beyond/arch-decomposed.yaml --out results/beyond/arch-decomposed.mcap
traj: paths/through-arch.yaml
scene: scenes/arch-decomposed.yaml
lambda: 0.005
dmin: 0.02
dmin_constraint: true
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
