# Fig. 4a-e: rectangle, Lambda = 0.002, d_min = 0.02 m: converges, follows, no collision.
# Khan, Li, Luo (2020), Section IV. Run by hand:
#   baornn run --config experiments/paper/fig4-rect-a.yaml --out results/paper/fig4-rect-a.mcap
# (`make paper` runs every file here). Defaults: iiwa14, default scene, Ts = 1 ms,
# c1 = 0.002, c2 = 2, beta = 1, start at home, the whole path (50 s).
traj: rectangle
lambda: 0.002
dmin: 0.02
dmin_constraint: true
seed: 0
velocity_limits: false  # the paper's setting (docs/limits.md)
