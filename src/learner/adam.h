// One step of LibTorch's Adam (torch::optim::Adam without amsgrad) in one pass over each parameter.
#pragma once

#include <torch/torch.h>

namespace uav_dqn::learner {

// The same update as adam.step(): the same moments, bias corrections and epsilon, the state kept
// in `adam` itself (so a checkpoint saves and loads it as LibTorch's Adam does), parameters
// without a gradient skipped. Where Adam::step runs six LibTorch kernels over a parameter (each a
// pass over memory), this reads the parameter, its gradient and moments once and writes them once
// (measured: Adam was 9 % of an improved update, 3.9M parameters). Float32 parameters only
// (every parameter is float32 in training: network.h); throws std::invalid_argument otherwise.
void adamStep(torch::optim::Adam& adam);

}  // namespace uav_dqn::learner
