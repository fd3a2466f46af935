# The paper's rectangular path (Khan, Li, Luo 2020, Section IV-A).
# Traversed once at constant speed along the perimeter, starting at the first corner.
# Units: metres (world frame, robot base at the origin) and seconds.
type: rectangle
name: rectangle
corners:
  - [0.2, 0.6, 0.8]
  - [-0.1, 0.6, 0.8]
  - [-0.1, 0.6, 0.2]
  - [0.2, 0.6, 0.2]
duration: 50.0
