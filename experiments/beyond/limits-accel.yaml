# Motions a real arm can execute (claim 5), with an acceleration limit too: the default
# circle with the URDF's velocity limits and |q_k+1 - 2 q_k + q_k-1| <= A Ts^2 at
# A = 50 rad/s^2 for every joint (a quarter of the 10-ms acceleration peaks of the run
# without limits; 0 to the slowest joint's 1.31 rad/s in 26 ms). docs/limits.md says why.
# Run by hand:
#   baornn run --config experiments/beyond/limits-accel.yaml --out results/beyond/limits-accel.mcap
traj: circle
lambda: 0.005
dmin: 0.02
dmin_constraint: true
duration: 30
seed: 0
accel_limits: 50
