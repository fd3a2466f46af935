# The "beyond" two-obstacle world (the same as tests/data/two_obstacles.yaml): a box and a
# sphere on either side of the paper's circle (plane y = 0.6 m), between the KUKA LBR iiwa 14
# and the path. Every evaluation takes the minimum over both. Units: metres and radians.
obstacles:
  - name: block
    box: {size: [0.12, 0.10, 0.16]}
    position: [0.30, 0.38, 0.35]
    rpy: [0.0, 0.0, 0.4]
  - name: ball
    sphere: {radius: 0.06}
    position: [-0.22, 0.40, 0.78]
