# Orientation-weight sweep: the tool-down circle (trajectories/circle-down.yaml) from home,
# 25 s each (the hand turns 180 degrees first), 3 seeds per weight: 5 x 3 = 15 runs.
# docs/orientation.md ("The weight") reads it with
#   baornn sweep sweeps/orientation-weight.yaml --workers 2
#   baornn report results/sweeps/orientation-weight/*.mcap --settle-tol 0.001 \
#       --group-by orientation_weight -f markdown
name: orientation-weight
out: ../results/sweeps/orientation-weight
base:
  traj: circle-down
  lambda: 0.005
  duration: 25
grid:
  orientation_weight: [0.0573, 0.1, 0.2, 0.3, 0.5]
seeds: 3
