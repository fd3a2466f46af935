# The right iiwa's path in the two-iiwa world: the paper's circle as that robot sees it from
# its base (1.1 m from the left one's, facing it), half a turn behind the left one's. In the
# world: centre 0.5 m from the left base, in a plane 0.1 m from the left circle's, the same
# size, so the two overlap seen along y and the hands meet twice per turn (at mid-height).
# Units: metres (world frame, the left robot's base at the origin) and seconds.
type: circle
name: two-iiwa-right
center: [0.0, 0.5, 0.5]
axis_a: [-1.0, 0.0, 0.0]
axis_b: [0.0, 0.0, 1.0]
radius: 0.2
duration: 50.0
phase: 3.141592653589793
