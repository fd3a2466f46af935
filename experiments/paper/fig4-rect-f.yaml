# Fig. 4f-j: rectangle, Lambda = 0.0002, d_min = 0.002 m: smaller clearance than 4a-e.
# Khan, Li, Luo (2020), Section IV. Run by hand:
#   baornn run --config experiments/paper/fig4-rect-f.yaml --out results/paper/fig4-rect-f.mcap
# (`make paper` runs every file here). Defaults: iiwa14, default scene, Ts = 1 ms,
# c1 = 0.002, c2 = 2, beta = 1, start at home, the whole path (50 s).
traj: rectangle
lambda: 0.0002
dmin: 0.002
dmin_constraint: true
seed: 0
velocity_limits: false  # the paper's setting (docs/limits.md)
