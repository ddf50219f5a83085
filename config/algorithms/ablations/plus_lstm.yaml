# Ablation: the traditional Double DQN plus one improvement of the paper alone: an LSTM after the backbone.
name: plus_lstm
seed: 0
torch_threads: 1
network:
  input_size: 103
  num_actions: 25
  recurrent: true
  lstm_units: 512
  fc_units: 1024
  feature_noise_std: 0.0
replay:
  capacity: 10000
  prioritized: false
  sequence_length: 8    # trained through time as in improved.yaml
  burn_in: 4
exploration:
  schedule: linear
  eps_min: 0.1
  eps_max: 0.95
  wait_before_train: 5000
  saturation: 100000
update:
  batch_size: 4         # sequences: 4 x 8 = 32 transitions, as in improved.yaml
  gamma: 0.99
  learning_rate: 1.0e-4
  loss: mse
  grad_clip_norm: 10.0
  target_update_interval: 2000
  train_interval: 2
