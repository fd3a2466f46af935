# Two obstacles at once (a box and a sphere) for the KUKA iiwa 14 and the paper's circle
# (plane y = 0.6 m): the engine tests' and `make bench`'s two-obstacle world. Units: m, rad.
obstacles:
  - name: block
    box: {size: [0.12, 0.10, 0.16]}
    position: [0.30, 0.38, 0.35]
    rpy: [0.0, 0.0, 0.4]
  - name: ball
    sphere: {radius: 0.06}
    position: [-0.22, 0.40, 0.78]
