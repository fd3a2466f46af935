# A tiny sweep for tests and quick checks: 2 Lambda x 2 seeds on the first 0.3 s of the circle.
name: tiny
out: results/tiny
base:
  traj: circle
  duration: 0.3
grid:
  lambda: [0.0005, 0.005]
seeds: 2
