# One sphere beside the 11-link arm (mypkg/urdf/snake11.urdf) and the paper's circle.
obstacles:
  - name: ball
    sphere: {radius: 0.05}
    position: [0.05, 0.35, 0.55]
