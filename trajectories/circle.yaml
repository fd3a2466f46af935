# The paper's circular path, eq. 26: x = center + r cos(2 pi t/T) axis_a + r sin(2 pi t/T) axis_b.
# The paper gives no radius or duration; we use r = 0.2 m and T = 50 s (docs/method.md, "Decisions").
# Units: metres (world frame, robot base at the origin) and seconds.
type: circle
name: circle
center: [0.0, 0.6, 0.5]
axis_a: [1.0, 0.0, 0.0]
axis_b: [0.0, 0.0, 1.0]
radius: 0.2
duration: 50.0
