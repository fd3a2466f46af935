# The paper's circle (as circle.yaml) with the tool pointing down: the end-effector frame held
# at roll-pitch-yaw [pi, 0, 0] (its z axis along -z of the world) the whole way round.
# Units: metres, seconds, radians. docs/orientation.md describes the orientation keys.
type: circle
name: circle-down
center: [0.0, 0.6, 0.5]
axis_a: [1.0, 0.0, 0.0]
axis_b: [0.0, 0.0, 1.0]
radius: 0.2
duration: 50.0
orientation: {rpy: [3.141592653589793, 0.0, 0.0]}
