# A path through the opening of the arch of scenes/arch-*.yaml (opening centred on
# (0, 0.6, 0.5), slab y in [0.56, 0.64]): the end effector holds (0, 0.44, 0.5) for 5 s
# (the arm converges from home), then pokes straight through the opening to y = 0.76 in
# 12 s (2.7 cm/s) and holds there, its hand and forearm inside the arch, until t = 24 s.
# Units: metres (world frame, robot base at the origin) and seconds.
type: waypoints
name: through-arch
times: [0, 5, 17, 24]
points:
  - [0.0, 0.44, 0.5]
  - [0.0, 0.44, 0.5]
  - [0.0, 0.76, 0.5]
  - [0.0, 0.76, 0.5]
