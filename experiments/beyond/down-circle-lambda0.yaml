# As down-circle.yaml with avoidance off (Lambda = 0, the d_min constraint off, as the
# paper's Fig. 3): the tool-down circle then takes the arm into the rock.
traj: circle-down
lambda: 0.0
dmin: 0.02
dmin_constraint: false
duration: 30
seed: 0
# The setting this claim was stated and measured in (the paper's: no joint velocity limits;
# claim 5 measures what the limits change).
velocity_limits: false
