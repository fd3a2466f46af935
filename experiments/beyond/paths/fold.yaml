# A path that folds the arm onto itself: the hand goes from in front of the robot down to its
# base plate and back. At (0.08, 0, 0.05) the flange (link_7) lies inside the base's hull
# (link_0, radius 0.085 m), so tracking it makes the two links intersect unless
# --self-collision keeps them dself_min apart. Held still for the first 7 s (the arm
# converges from home), then 12 s down, 4 s held, 12 s back.
# Units: metres (world frame, robot base at the origin) and seconds.
type: waypoints
name: fold
times: [0, 7, 19, 23, 35]
points:
  - [0.30, 0.25, 0.35]
  - [0.30, 0.25, 0.35]
  - [0.08, 0.00, 0.05]
  - [0.08, 0.00, 0.05]
  - [0.30, 0.25, 0.35]
