# The "beyond" moving-obstacle world: a ball (radius 0.05 m) that crosses the plane of the
# paper's circle (y = 0.6 m, centre [0, 0.6, 0.5], radius 0.2 m) while the arm tracks it.
# Its centre moves linearly through the waypoints below (t in s, points in m): from in front
# of the arm (y = 0.40) through the circle's plane to behind it (y = 0.80) and back, holding
# its last point after t = 40 s. Units: metres and seconds.
obstacles:
  - name: ball
    sphere: {radius: 0.05}
    motion:
      type: waypoints
      times: [0, 20, 40]
      points: [[0.35, 0.40, 0.50], [-0.35, 0.80, 0.50], [0.35, 0.40, 0.50]]
