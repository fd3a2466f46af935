# One dual-arm URDF (scripts/make_dual_iiwa.py): two iiwa arms on a torso with a shared waist
# joint. Each hand tracks its own circle; the controlled joints are the waist and both arms.
#   baornn run --config experiments/beyond/dual-arm.yaml --out results/beyond/dual-arm.mcap
traj: circle
urdf: ../../meshes/dual_iiwa/dual_iiwa.urdf
scene: scenes/empty.yaml
lambda: 0.005
# A start pose near the paths' start (the arms point sideways at home: converging from there
# takes most of a turn); waist, then the left and the right arm.
q0: [0.0, -0.63, 0.89, -0.12, -1.37, 0.07, 0.32, 0.04, 0.59, 0.9, 0.17, -1.31, -0.01, 0.51, -0.06]
tasks:
  - {ee_link: left_flange, traj: paths/dual-left.yaml}
  - {ee_link: right_flange, traj: paths/dual-right.yaml}
