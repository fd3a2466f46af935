# One dual-arm URDF (scripts/make_dual_iiwa.py): two iiwa arms on a torso with a shared waist
# joint. Each hand tracks its own circle; the controlled joints are the waist and both arms.
#   baornn run --config experiments/beyond/dual-arm.yaml --out results/beyond/dual-arm.mcap
traj: circle
urdf: ../../meshes/dual_iiwa/dual_iiwa.urdf
scene: scenes/empty.yaml
lambda: 0.005
tasks:
  - {ee_link: left_flange, traj: paths/dual-left.yaml}
  - {ee_link: right_flange, traj: paths/dual-right.yaml}
