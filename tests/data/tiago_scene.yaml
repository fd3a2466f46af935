# A 3 cm ball beside TIAGo's bench circle (tests/data/tiago_circle.yaml), in front of the palm.
obstacles:
  - name: ball
    sphere: {radius: 0.03}
    position: [0.80, -0.12, 0.79]
