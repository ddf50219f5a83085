// The Q-networks (LibTorch). Backbone (PEDRA's C3F2): conv 7x7/96 stride 4 VALID, ReLU, max-pool
// 3/2; conv 5x5/64 VALID, ReLU, max-pool 2/2; conv 3x3/64 SAME, ReLU: 4x4x64 = 1024 features at
// 103x103. Traditional head: FC fc_units ReLU, FC num_actions. Improved: Gaussian feature noise,
// LSTM(lstm_units), FC fc_units ReLU, FC num_actions. Optional dueling head (V + A - mean A).
// The layers compute in float32 or, where the CPU has bfloat16 matrix units, in bfloat16
// (autocast); weights, outputs and everything after them stay float32.
#pragma once

#include <string>

#include <torch/torch.h>

#include "learner/backend.h"
#include "learner/config.h"

namespace uav_dqn::learner {

// uint8 HWC frames [..., S, S, C] -> [..., C, S, S] (a channels-last view) in `dtype` (float32 or
// bfloat16): per image, its first colour_channels channels (-1: all; NetworkConfig::colourChannels)
// standardised together, (x - mean) / max(std, 1/sqrt(count)), and the others (depth) x / 255.
torch::Tensor preprocess(const torch::Tensor& frames_u8, torch::ScalarType dtype = torch::kFloat32,
                         int colour_channels = -1);

class QNetworkImpl : public torch::nn::Module {
 public:
  explicit QNetworkImpl(const NetworkConfig& config);

  // x: [T, N, C, S, S] preprocessed (C = config.channels()); returns Q [T, N, A] (float32). For the recurrent network the
  // state is carried over time from `state`, and where reset[t][i] (a [T, N] bool tensor,
  // optional) is set it restarts from (h0, c0) before frame t. Only frames in [grad_from,
  // grad_until) are computed with gradient (the burn-in before, the last next-state frames after;
  // -1: to the end). `noise`: add the feature noise (std feature_noise_std times the features' own
  // std over the frames with gradient).
  torch::Tensor forward(const torch::Tensor& x, RecurrentState& state, bool noise, const torch::Tensor& reset = {},
                        const RecurrentState& initial = {}, int64_t grad_from = 0, int64_t grad_until = -1);

  // The same in two halves, for the part that depends on one frame alone, computed once and
  // reused (the target network's, per replay frame; no gradient, no noise): frameOutputs [M, 3, S,
  // S] -> [M, frameOutputSize()] float32 are a feed-forward network's Q-values, and a recurrent
  // one's LSTM input projections (the backbone's features times W_ih plus b_ih, before the
  // recurrence); forwardFromFrameOutputs [T, N, frameOutputSize()] -> Q [T, N, A] does the rest.
  torch::Tensor frameOutputs(const torch::Tensor& x);
  torch::Tensor forwardFromFrameOutputs(const torch::Tensor& o, RecurrentState& state, const torch::Tensor& reset = {},
                                        const RecurrentState& initial = {});
  int64_t frameOutputSize() const { return config_.recurrent ? 4 * config_.lstm_units : config_.num_actions; }

  torch::Tensor features(const torch::Tensor& x);  // [M, C, S, S] -> [M, F]
  int64_t featureSize() const { return feature_size_; }
  const NetworkConfig& config() const { return config_; }
  Precision precision() const { return precision_; }
  // The dtype its convolutions compute in: what preprocess() should give it.
  torch::ScalarType inputType() const {
    return precision_ == Precision::kBFloat16 ? torch::kBFloat16 : torch::kFloat32;
  }
  // uint8 frames [..., S, S, C] as this network takes them: preprocess() in its dtype, with its
  // input's colour channels standardised. Acting and learning both go through here.
  torch::Tensor input(const torch::Tensor& frames_u8) const {
    if (frames_u8.dim() < 3 || frames_u8.size(-1) != config_.channels())
      throw std::invalid_argument("the network (input " + config_.input + ") takes frames of " +
                                  std::to_string(config_.channels()) + " channels");
    return preprocess(frames_u8, inputType(), config_.colourChannels());
  }
  // After loading weights: every parameter float32, the convolutions' weights channels-last.
  void restoreLayout();
  // The std of the backbone's features over the frames with gradient of the last forward (NaN before).
  double lastFeatureStd() const { return last_feature_std_; }

 private:
  torch::Tensor head(const torch::Tensor& f);  // [M, F or units] -> [M, A]
  // After the backbone: features [T, N, F] (with gradient in [grad_from, grad_until)) -> Q [T, N, A].
  torch::Tensor afterBackbone(const torch::Tensor& f_any, RecurrentState& state, const torch::Tensor& reset,
                              const RecurrentState& initial, int64_t grad_from, int64_t grad_until, bool all_grad);
  // The LSTM's recurrence, step by step in float32, and the head: input projections xp [T, N, 4U]
  // (with gradient in [grad_from, grad_until)) -> Q [T, N, A].
  torch::Tensor recurrence(const torch::Tensor& xp, RecurrentState& state, const torch::Tensor& reset,
                           const RecurrentState& initial, int64_t grad_from, int64_t grad_until);

  NetworkConfig config_;
  Precision precision_ = Precision::kFloat32;
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr};
  torch::nn::LSTM lstm_{nullptr};
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr}, value_{nullptr};
  int64_t feature_size_ = 0;
  double last_feature_std_ = std::numeric_limits<double>::quiet_NaN();
};
TORCH_MODULE(QNetwork);

// Double DQN targets (Eq. 5): r + gamma * (1 - terminal) * Q_target(s', argmax_a Q_online(s', a)).
// q_online_next, q_target_next: [..., A]; rewards, terminals: [...]; gamma a number or a tensor
// broadcast against rewards (gamma^n for n-step returns).
torch::Tensor doubleDqnTargets(const torch::Tensor& q_online_next, const torch::Tensor& q_target_next,
                               const torch::Tensor& rewards, const torch::Tensor& terminals, double gamma);
torch::Tensor doubleDqnTargets(const torch::Tensor& q_online_next, const torch::Tensor& q_target_next,
                               const torch::Tensor& rewards, const torch::Tensor& terminals,
                               const torch::Tensor& discount);

}  // namespace uav_dqn::learner
