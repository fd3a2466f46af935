# Fig. 3: rectangle with avoidance off (Lambda = 0, d_min constraint ignored): links collide.
# Khan, Li, Luo (2020), Section IV. Run by hand:
#   baornn run --config experiments/paper/fig3-rectangle.yaml --out results/paper/fig3-rectangle.mcap
# (`make paper` runs every file here). Defaults: iiwa14, default scene, Ts = 1 ms,
# c1 = 0.002, c2 = 2, beta = 1, start at home, the whole path (50 s).
traj: rectangle
lambda: 0
dmin: 0.02
dmin_constraint: false
seed: 0
velocity_limits: false  # the paper's setting (docs/limits.md)
