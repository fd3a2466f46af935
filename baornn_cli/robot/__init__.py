"""The robot: a URDF read by yourdfpy, compiled into a kinematic chain and link geometry."""
