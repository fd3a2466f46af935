# Theorem 1: for a fixed reference g_{k+1} <= g_k. A single point held for 10 s, with the
# obstacle penalty and the d_min constraint active; REPORT.md counts objective increases.
# Run by hand:
#   baornn run --config experiments/paper/theorem1-point.yaml --out results/paper/theorem1-point.mcap
traj: point
lambda: 0.005
dmin: 0.02
dmin_constraint: true
seed: 0
velocity_limits: false  # the paper's setting (docs/limits.md)
