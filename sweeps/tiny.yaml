# A tiny sweep for quick checks (a few seconds): 2 Lambda x 2 seeds on the first 0.3 s of the
# circle. Output: results/sweeps/tiny/.   baornn sweep sweeps/tiny.yaml --plot
name: tiny
out: ../results/sweeps/tiny
base:
  traj: circle
  duration: 0.3
grid:
  lambda: [0.0005, 0.005]
seeds: 2
