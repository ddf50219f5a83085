// The Q-networks (LibTorch). Backbone: conv 7x7/96 stride 4, ReLU, max-pool 3/2; conv 5x5/64
// (SAME), ReLU, max-pool 2/2; conv 3x3/64 SAME, ReLU. Traditional head: FC fc_units ReLU, FC
// num_actions. Improved: Gaussian feature noise, LSTM(lstm_units), FC fc_units ReLU, FC num_actions.
#pragma once

#include <torch/torch.h>

#include "learner/config.h"

namespace uav_dqn::learner {

// The LSTM state, [1, batch, lstm_units] each; undefined tensors mean zeros.
struct RecurrentState {
  torch::Tensor h, c;
  bool defined() const { return h.defined() && c.defined(); }
};

// uint8 HWC rgb frames [..., S, S, 3] -> float [..., 3, S, S] (a channels-last view), each image standardised
// (x - mean) / max(std, 1/sqrt(numel)).
torch::Tensor preprocess(const torch::Tensor& frames_u8);

class QNetworkImpl : public torch::nn::Module {
 public:
  explicit QNetworkImpl(const NetworkConfig& config);

  // x: [T, N, 3, S, S] preprocessed; returns Q [T, N, A]. For the recurrent network the state is
  // carried over time from `state`, and where reset[t][i] (a [T, N] bool tensor, optional) is set
  // it restarts from (h0, c0) before frame t. Only frames in [grad_from, grad_until) are computed
  // with gradient (the burn-in before, the last next-state frames after; -1: to the end).
  // `noise`: add the feature noise.
  torch::Tensor forward(const torch::Tensor& x, RecurrentState& state, bool noise, const torch::Tensor& reset = {},
                        const RecurrentState& initial = {}, int64_t grad_from = 0, int64_t grad_until = -1);

  torch::Tensor features(const torch::Tensor& x);  // [M, 3, S, S] -> [M, F]
  int64_t featureSize() const { return feature_size_; }
  const NetworkConfig& config() const { return config_; }

 private:
  torch::Tensor head(const torch::Tensor& f);  // [M, F or units] -> [M, A]

  NetworkConfig config_;
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr};
  torch::nn::LSTM lstm_{nullptr};
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
  int64_t feature_size_ = 0;
};
TORCH_MODULE(QNetwork);

// Double DQN targets (Eq. 5): r + gamma * (1 - terminal) * Q_target(s', argmax_a Q_online(s', a)).
// q_online_next, q_target_next: [..., A]; rewards, terminals: [...].
torch::Tensor doubleDqnTargets(const torch::Tensor& q_online_next, const torch::Tensor& q_target_next,
                               const torch::Tensor& rewards, const torch::Tensor& terminals, double gamma);

}  // namespace uav_dqn::learner
