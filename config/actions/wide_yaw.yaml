# PEDRA's grid (pedra.yaml) with twice its heading changes: up to 42.6 degrees in one 0.4 m step,
# a turn of 90 degrees in 3 steps (1.2 m) instead of 5 (2 m). The ablation of the action grid
# (results/depth_d435/README.md): in rooms and offices most flights end by the crash flag, a wall
# ahead closer than the crash threshold, which a sharper turn may leave in time.
actions:
  name: wide_yaw
  climb_angles_deg: [-12.0, -6.0, 0.0, 6.0, 12.0]
  yaw_angles_deg: [-42.6, -21.3, 0.0, 21.3, 42.6]
  step_length_m: 0.4
