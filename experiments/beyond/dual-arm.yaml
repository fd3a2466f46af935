# One dual-arm URDF (scripts/make_dual_iiwa.py): two iiwa arms on a torso with a shared waist
# joint. Each hand tracks its own circle; the controlled joints are the waist and both arms.
#   baornn run --config experiments/beyond/dual-arm.yaml --out results/beyond/dual-arm.mcap
traj: circle
urdf: ../../meshes/dual_iiwa/dual_iiwa.urdf
scene: scenes/empty.yaml
lambda: 0.005
# 15 joints: a random direction's share along the useful ones is smaller than on 7, so the
# antenna gain is doubled (c1 = 0.004; the paper's 0.002 lags the hands by ~6 mm here).
c1: 0.004
# A start pose near the paths' start (the arms point sideways at home: converging from there
# takes most of a turn); waist, then the left and the right arm.
q0: [0.0, -0.63, 0.89, -0.12, -1.37, 0.07, 0.32, 0.04, 0.59, 0.9, 0.17, -1.31, -0.01, 0.51, -0.06]
tasks:
  - {ee_link: left_flange, traj: paths/dual-left.yaml}
  - {ee_link: right_flange, traj: paths/dual-right.yaml}
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
