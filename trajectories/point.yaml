# A fixed reference: one point held for 10 s (a single-waypoint path). With it the objective
# g may never increase (the paper's Theorem 1); `make paper` checks that on this path.
# Units: metres and seconds.
type: waypoints
name: point
times: [0.0]
points: [[0.1, 0.6, 0.5]]
duration: 10.0
