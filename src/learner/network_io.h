// The weight files' format, shared by the policy (policy.cpp) and the learner's checkpoints
// (dqn.cpp); internal to the two libraries.
#pragma once

#include <string>

#include <torch/torch.h>

#include "learner/network.h"

namespace uav_dqn::learner {

constexpr const char* kCheckpointFormat = "uav_dqn-checkpoint-1";
constexpr const char* kPolicyFormat = "uav_dqn-policy-1";

void copyWeights(QNetwork& from, QNetwork& to);
// A string entry of an archive; throws CheckpointError when it is not one.
std::string readString(torch::serialize::InputArchive& a, const std::string& key);
// Reads the network weights of an archive into a fresh network of `config`, checking the format
// and the signature first.
QNetwork readNetwork(torch::serialize::InputArchive& archive, const std::string& key, const NetworkConfig& config,
                     const std::string& source);
// A policy file of `net` (kPolicyFormat): its signature, the algorithm's name, the weights
// (rounded to bfloat16 with bfloat16_weights).
std::string writePolicy(QNetwork& net, const NetworkConfig& config, const std::string& algorithm, bool bfloat16_weights);

}  // namespace uav_dqn::learner
