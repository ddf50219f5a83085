// The LSTM's recurrence for training, in float32, with LibTorch's weights and gate order (i, f,
// g, o): the input projections of every frame come in computed (one matmul, network.cpp), the
// steps run here with their own backward.
#pragma once

#include <torch/torch.h>

namespace uav_dqn::learner {

// The outputs h_t [T, N, U] of the steps over xp [T, N, 4U] (x_t W_ih^T + b_ih) from (h, c)
// [N, U]; where reset [T, N] (bool, optional) is set, the state restarts from (h0, c0) [N, U]
// before step t. Steps in [grad_from, grad_until) have gradient (to xp, w_hh, b_hh), from the
// state before grad_from detached; the others have none. (h, c) become the state after the last
// step. The same values as LibTorch's LSTM; the backward is written out, so that the weights'
// gradient is one matmul over all steps (autograd adds one per step: 6 % of an improved update).
torch::Tensor lstmRecurrence(const torch::Tensor& xp, torch::Tensor& h, torch::Tensor& c, const torch::Tensor& reset,
                             const torch::Tensor& h0, const torch::Tensor& c0, const torch::Tensor& w_hh,
                             const torch::Tensor& b_hh, int64_t grad_from, int64_t grad_until);

}  // namespace uav_dqn::learner
