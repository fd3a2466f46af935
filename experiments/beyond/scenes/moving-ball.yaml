# A ball (radius 5 cm) that crosses the plane of the paper's circle (y = 0.6 m) through the
# circle's top point (0, 0.6, 0.7), from in front (y = 0.95) to behind (y = 0.25), between
# t = 8 s and 18 s (7 cm/s); it waits at either end. The arm tracking the circle is at the
# top at t = 12.5 s, so the ball meets the end effector and then the forearm.
# Units: metres and seconds.
obstacles:
  - name: ball
    sphere: {radius: 0.05}
    motion:
      type: waypoints
      times: [0, 8, 18, 30]
      points: [[0.0, 0.95, 0.7], [0.0, 0.95, 0.7], [0.0, 0.25, 0.7], [0.0, 0.25, 0.7]]
