# Ablation: the traditional Double DQN plus one improvement of the paper alone: the dynamic exploration schedule (Eq. 6).
name: plus_dynamic_exploration
seed: 0
torch_threads: 1
network:
  input_size: 103
  num_actions: 25
  recurrent: false
  fc_units: 1024
  feature_noise_std: 0.0
replay:
  capacity: 10000
  prioritized: false
  sequence_length: 1
  burn_in: 0
exploration:
  schedule: dynamic
  alpha: 4.6
  beta: 1.0
  eps_min: 0.1
  eps_max: 0.95
  wait_before_train: 5000
  saturation: 100000
update:
  batch_size: 32
  gamma: 0.99
  learning_rate: 1.0e-4
  loss: mse
  grad_clip_norm: 10.0
  target_update_interval: 2000
  train_interval: 2
