# A preset that learns fast within the paper's budget (150k iterations), beside the two faithful
# ones. It keeps the paper's backbone, replay size, batch, gamma, replay ratio and budget, and
# changes what the DQN literature shows speeds learning from pixels. Every key is optional;
# unknown keys are errors.
name: tuned
seed: 0
torch_threads: 1
network:
  input_size: 103
  num_actions: 25
  # Feed-forward: the LSTM costs ~2x per update and a monocular avoidance step is decided from the
  # current frame (the reactive rule needs nothing else); n-step returns need it too (below).
  recurrent: false
  fc_units: 1024
  dueling: true            # V + A - mean(A): a state's value is learnt from every action taken in
                           # it (Wang et al. 2016), which matters with 25 actions and few visits each
  feature_noise_std: 0.0   # no feature noise: exploration comes from the schedule
  backbone: c3f2
  precision: auto          # bfloat16 where the CPU has matrix units for it
replay:
  capacity: 10000          # the paper's (PEDRA's) buffer
  prioritized: true        # Eqs. 7-8: rare crashes are replayed more often (Schaul et al. 2016)
  alpha: 0.6
  beta0: 0.4
  beta_anneal_updates: 72500   # the run's updates: (150000 - 5000) / 2
  priority_floor: 1.0e-6
exploration:
  schedule: dynamic        # Eq. 6 ...
  eps_min: 0.1
  eps_max: 0.95
  alpha: 4.6
  beta: 1.0
  wait_before_train: 5000
  saturation: 60000        # ... mostly greedy by ~40k iterations (PEDRA's 100k leaves half the
                           # budget at < 90 % greedy, so most flights are not the policy's own)
update:
  batch_size: 32
  gamma: 0.99
  n_step: 3                # 3-step returns: a crash reaches the Q-values 3 steps (1.2 m) earlier per
                           # update; Rainbow's ablation ranks it among the largest gains (Hessel 2018)
  learning_rate: 1.0e-4    # Adam
  loss: huber              # PEDRA's own loss: Q is in the tens here, MSE gradients grow with the error
  grad_clip_norm: 10.0
  target_update_interval: 1000   # updates: ~72 copies in a 150k run (values propagate ~72 x n steps)
  train_interval: 2        # iterations per update (the paper's replay ratio)
