# Fig. 5f-j: circle, Lambda = 0.0005, d_min = 0.002 m: smaller clearance than 5a-e.
# Khan, Li, Luo (2020), Section IV. Run by hand:
#   baornn run --config experiments/paper/fig5-circle-f.yaml --out results/paper/fig5-circle-f.mcap
# (`make paper` runs every file here). Defaults: iiwa14, default scene, Ts = 1 ms,
# c1 = 0.002, c2 = 2, beta = 1, start at home, the whole path (50 s).
traj: circle
lambda: 0.0005
dmin: 0.002
dmin_constraint: true
seed: 0
velocity_limits: false  # the paper's setting (docs/limits.md)
