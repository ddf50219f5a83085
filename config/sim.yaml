# Simulator defaults (PEDRA's action model). Loaded into the sim node's private namespace.
actions:
  climb_angles_deg: [-12.0, -6.0, 0.0, 6.0, 12.0]   # elevation of the motion, positive up (paper's "pitch")
  yaw_angles_deg: [-21.3, -10.7, 0.0, 10.7, 21.3]   # heading change, positive to the left (REP 103)
  step_length_m: 0.4
body_radius_m: 0.2          # collision sphere of the drone
step_duration_s: 0.1        # sim time per lock-step
camera_offset_m: [0.1, 0.0, 0.0]   # camera_link in base_link
