# The action grid of PEDRA and the paper: 5 climb angles x 5 heading changes, one step of
# step_length_m each (action index = climb index * 5 + yaw index; 12 = straight on). Loaded into the
# sim node's private namespace by sim.launch (actions:=pedra, the default) and into policy_node's
# by deploy.launch; a policy's training.yaml names the preset it was trained with, and evaluation
# and policy_node refuse to fly it with another.
actions:
  name: pedra
  climb_angles_deg: [-12.0, -6.0, 0.0, 6.0, 12.0]   # elevation of the motion, positive up (paper's "pitch")
  yaw_angles_deg: [-21.3, -10.7, 0.0, 10.7, 21.3]   # heading change, positive to the left (REP 103)
  step_length_m: 0.4
