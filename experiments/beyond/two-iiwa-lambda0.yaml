# Claim 5, contrast: the two-iiwa world of two-iiwa.yaml with avoidance off (Lambda = 0, no
# d_min constraint): each arm tracks its circle through the other, and the arms collide.
traj: circle
lambda: 0
dmin_constraint: false
robots:
  - name: left
  - name: right
    base: {position: [0, 1.1, 0], rpy: [0, 0, 3.141592653589793]}
tasks:
  - {ee_link: left/flange, traj: paths/two-iiwa-left.yaml}
  - {ee_link: right/flange, traj: paths/two-iiwa-right.yaml}
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
