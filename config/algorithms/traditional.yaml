# The traditional Double DQN baseline: the same backbone, FC head, uniform replay, linear growth
# of the greedy probability. Everything else as in improved.yaml.
name: traditional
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
  schedule: linear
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
