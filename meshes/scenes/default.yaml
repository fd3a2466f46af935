# Default scene: one non-convex "arbitrarily shaped" obstacle in front of the
# KUKA LBR iiwa 14, between its base and the paper's paths (rectangle and
# circle in the plane y = 0.6 m). Tracking either path with Lambda = 0 drives
# links through it; with avoidance the paths stay reachable around it.
# Units: metres and radians; rpy is fixed-axis XYZ (R = Rz(yaw) Ry(pitch) Rx(roll)).
# The mesh is made by scripts/make_obstacle.py; move it by editing `position`.
obstacles:
  - name: rock
    mesh: obstacle.stl
    position: [0.10, 0.32, 0.50]
    rpy: [0.3, -0.2, 0.5]
    scale: 1.0
