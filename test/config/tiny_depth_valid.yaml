# tiny_depth.yaml with the depth's valid channel (network.depth_valid_channel): policy_node's
# rostest with two input channels.
name: tiny_depth_valid
network: {input_size: 64, input: depth, depth_valid_channel: true, num_actions: 25, recurrent: true, lstm_units: 32, fc_units: 64,
          feature_noise_std: 0.1, feature_noise_until: 300}
replay: {capacity: 3000, prioritized: true, beta_anneal_updates: 500, sequence_length: 2, burn_in: 1}
exploration: {schedule: dynamic, eps_min: 0.1, eps_max: 0.9, wait_before_train: 100, saturation: 600}
update: {batch_size: 16, learning_rate: 1.0e-3, target_update_interval: 50, train_interval: 2}
