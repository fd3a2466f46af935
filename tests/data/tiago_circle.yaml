# A 4 cm circle around TIAGo's palm at the bench start pose (q0 in scripts/bench.py), in the
# vertical plane facing the robot. Units: metres and seconds.
type: circle
name: tiago_circle
center: [0.8055, 0.0942, 0.7886]
axis_a: [0.0, 1.0, 0.0]
axis_b: [0.0, 0.0, 1.0]
radius: 0.04
duration: 50.0
