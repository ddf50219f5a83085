name: improved_depth_replay
seed: 1
torch_threads: 1
network:
  input_size: 103
  input: depth
  depth_max_m: 20
  depth_hole_fill_px: 0
  depth_valid_channel: false
  num_actions: 25
  recurrent: true
  lstm_units: 512
  fc_units: 1024
  feature_noise_std: 0.10000000000000001
  feature_noise_until: 50000
  noise_when_acting: false
  dueling: false
  backbone: c3f2
  precision: auto
replay:
  capacity: 100000
  prioritized: true
  alpha: 0.59999999999999998
  beta0: 0.40000000000000002
  beta_anneal_updates: 70000
  priority_floor: 9.9999999999999995e-07
  sequence_length: 8
  burn_in: 4
  stored_state: true
  eta: 0.90000000000000002
exploration:
  schedule: dynamic
  eps_min: 0.10000000000000001
  eps_max: 0.94999999999999996
  alpha: 4.5999999999999996
  beta: 1
  wait_before_train: 5000
  saturation: 100000
update:
  batch_size: 4
  gamma: 0.98999999999999999
  learning_rate: 0.0001
  loss: mse
  grad_clip_norm: 10
  target_update_interval: 2000
  train_interval: 2
  n_step: 1
  target_feature_cache: true
demonstrations:
  episode_share: 0
  until: 0
  margin: 0.80000000000000004
  weight: 1
