# Two obstacles at once around the paper's circle: a sphere where the default rock is
# (beside the upper arm) and a box above the path's right half (beside the forearm). With
# Lambda = 0 the arm hits both; BAORNN squeezes between them around t = 27 s.
# Units: metres.
obstacles:
  - name: sphere
    sphere: {radius: 0.06}
    position: [0.10, 0.32, 0.50]
  - name: box
    box: {size: [0.12, 0.12, 0.12]}
    position: [0.15, 0.25, 0.85]
