# A circle in front of the Panda-like test arm (tests/data/panda_like.urdf): radius 0.1 m,
# centre 0.47 m from its shoulder (well inside its ~0.86 m reach), in a plane tilted 45°
# towards the arm; it starts at the point nearest the arm's default start pose.
name: panda_circle
type: circle
center: [0.45, 0.0, 0.45]
axis_a: [-1, 0, 1]
axis_b: [0, 1, 0]
radius: 0.1
duration: 60.0
