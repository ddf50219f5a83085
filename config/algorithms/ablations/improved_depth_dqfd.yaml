# Ablation of the depth policy (improved_depth.yaml, otherwise unchanged): demonstrations in the
# style of DQfD (Hester et al. 2018). A quarter of the exploring episodes of the first 100,000
# iterations are flown by the gap rule; their transitions are marked in the replay and a
# large-margin loss (margin 0.8, weight 1, DQfD's values) holds the rule's action above the others
# there, beside the TD loss. The hypothesis of results/depth_d435/README.md: where the rule still
# wins (the corridors' first turns, the long corridor) its flights show the way the policy's own
# exploration finds late or not at all. The last 50,000 iterations are the policy's own.
name: improved_depth_dqfd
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
  capacity: 10000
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
demonstrations:
  episode_share: 0.25      # of the exploring episodes, drawn per episode (0: off, the paper's)
  until: 100000            # iterations during which they are drawn (0: the whole training)
  margin: 0.8              # max_a [Q(s,a) + margin (a != a_E)] - Q(s,a_E)
  weight: 1.0              # of the margin loss beside the TD loss
