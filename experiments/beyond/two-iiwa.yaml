# Two iiwa 14s on bases 1.1 m apart, facing each other, each tracking the paper's circle
# in its own base frame: the circles lie in parallel planes 0.1 m apart, so the hands meet
# in the shared space. BAORNN keeps the arms (and the rock) beyond d_min.
traj: circle
lambda: 0.005
dmin: 0.02
robots:
  - name: left
  - name: right
    base: {position: [0, 1.1, 0], rpy: [0, 0, 3.141592653589793]}
