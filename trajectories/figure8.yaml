# A custom path: an upright figure-eight in front of the robot, as inline waypoints
# joined by a periodic cubic spline (smooth closed loop, C2 everywhere).
#   x = 0.05 + 0.15 sin(2 th),  y = 0.6 + 0.05 cos(th),  z = 0.5 + 0.25 sin(th),  th = 2 pi t / 40
# Units: metres and seconds.
type: waypoints
name: figure8
interpolation: cubic
boundary: periodic
times: [0, 2.5, 5, 7.5, 10, 12.5, 15, 17.5, 20, 22.5, 25, 27.5, 30, 32.5, 35, 37.5, 40]
points:
  - [0.0500, 0.6500, 0.5000]
  - [0.1561, 0.6462, 0.5957]
  - [0.2000, 0.6354, 0.6768]
  - [0.1561, 0.6191, 0.7310]
  - [0.0500, 0.6000, 0.7500]
  - [-0.0561, 0.5809, 0.7310]
  - [-0.1000, 0.5646, 0.6768]
  - [-0.0561, 0.5538, 0.5957]
  - [0.0500, 0.5500, 0.5000]
  - [0.1561, 0.5538, 0.4043]
  - [0.2000, 0.5646, 0.3232]
  - [0.1561, 0.5809, 0.2690]
  - [0.0500, 0.6000, 0.2500]
  - [-0.0561, 0.6191, 0.2690]
  - [-0.1000, 0.6354, 0.3232]
  - [-0.0561, 0.6462, 0.4043]
  - [0.0500, 0.6500, 0.5000]
