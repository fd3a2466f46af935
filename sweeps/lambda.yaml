# Lambda sweep over both paper paths (full length, 50 s each), 5 seeds per cell:
# 2 paths x 5 Lambda x 5 seeds = 50 runs. d_min = 0.002 m so that the small Lambda
# values can finish (as the paper had to lower it for Fig. 4f/5f).
#   baornn sweep sweeps/lambda.yaml --workers 2 --plot
# Output: results/sweeps/lambda/ (one MCAP per run, results.*, summary.*, tradeoff.png).
name: lambda
out: ../results/sweeps/lambda
base:
  dmin: 0.002
grid:
  traj: [rectangle, circle]
  lambda: [0.0002, 0.0005, 0.002, 0.005, 0.01]
seeds: 5
