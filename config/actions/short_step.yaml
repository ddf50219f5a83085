# PEDRA's grid (pedra.yaml) with half its step: 0.2 m per action, the same climb angles and heading
# changes, so twice the decisions per metre and the turning circle of wide_yaw.yaml (a 90-degree
# turn in 1 m of path instead of 2 m). The step-length ablation (results/depth_d435/README.md): in
# rooms and offices most flights end by the crash flag, a wall ahead under the crash threshold,
# which a finer step may see coming and leave in time. 100 m takes 500 steps (evaluate.launch's
# max_episode_steps is 2000).
actions:
  name: short_step
  climb_angles_deg: [-12.0, -6.0, 0.0, 6.0, 12.0]
  yaw_angles_deg: [-21.3, -10.7, 0.0, 10.7, 21.3]
  step_length_m: 0.2
