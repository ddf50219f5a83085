# Ablation of the depth policy (improved_depth.yaml, otherwise unchanged): a replay of 100,000
# transitions instead of the paper's 10,000. A training on the world set flies ~55 steps an
# episode and 20 episodes in a world before the next is drawn, so 10,000 transitions hold the last
# ~180 episodes, about 9 worlds of the 6 kinds: each update learns from the few worlds flown last.
# 100,000 hold ~90 worlds. The hypothesis: the rooms and offices, where the shipped policy's
# flights end by the crash flag within 25 m (results/depth_d435/README.md), are forgotten between
# their visits. The replay ratio (updates per transition) is unchanged; memory and checkpoints
# grow ~10x (about 2 GB).
name: improved_depth_replay
seed: 0
torch_threads: 1
network:
  input_size: 103          # the depth image is resized to input_size x input_size
  input: depth             # rgb (the paper's) | depth | rgbd
  depth_max_m: 20.0        # depth read as the reward reads it: min(d, 20 m) / 20 m
  num_actions: 25
  recurrent: true          # LSTM after the backbone
  lstm_units: 512
  fc_units: 1024
  feature_noise_std: 0.1   # Gaussian noise on the backbone's features; 0 switches it off
  feature_noise_until: 50000   # env steps of the early phase that has the noise
  noise_when_acting: false
replay:
  capacity: 100000         # 10x the paper's 10,000 (the one change)
  prioritized: true        # Eqs. 7-8
  alpha: 0.6
  beta0: 0.4               # annealed to 1 over beta_anneal_updates
  beta_anneal_updates: 70000
  priority_floor: 1.0e-6
  # The LSTM is trained through time (R2D2): sequences of L = 8 transitions, each after B = 4
  # burn-in frames that only warm up the state, which starts from the state stored when acting.
  # batch_size counts sequences: 4 x 8 = the paper's 32 transitions per update, at 52 frames
  # (L = 1 took 66: 32 x (1 + 1) online + 32 target).
  sequence_length: 8
  burn_in: 4
  stored_state: true
  eta: 0.9                 # sequence priority: eta * max + (1 - eta) * mean |TD| (R2D2)
exploration:
  schedule: dynamic        # Eq. 6; probability of the GREEDY action, rising from eps_min to eps_max
  eps_min: 0.1
  eps_max: 0.95
  alpha: 4.6
  beta: 1.0
  wait_before_train: 5000  # w: every action is random before it
  saturation: 100000       # b (PEDRA's epsilon_saturation)
update:
  batch_size: 4            # sequences (of sequence_length transitions each)
  gamma: 0.99
  learning_rate: 1.0e-4
  loss: mse                # mse (Eq. 4) or huber
  grad_clip_norm: 10.0     # 0 switches clipping off
  target_update_interval: 2000   # updates (Dopamine/Rainbow: ~2000; PEDRA's 4000 gives only 18 copies in 150k)
  train_interval: 2        # iterations per update
