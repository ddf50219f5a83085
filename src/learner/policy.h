// The acting policy, free of ROS and of the learner: a trained network's weights loaded from an
// exported policy or a checkpoint, an action per observation, and the policy file written again
// (export_policy). The actor, the deploy node, the evaluation and the tools act through this header
// and the uav_dqn_policy library; the learner (learner/dqn.h) trains what it loads. A file that
// includes it compiles without <torch/torch.h>.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "learner/backend.h"
#include "learner/config.h"

namespace uav_dqn::learner {

class QNetwork;  // learner/network.h

// Every failure to read a checkpoint or a policy (missing, corrupt, another architecture) is a
// CheckpointError that says which; the learner or policy is unchanged when it is thrown.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Applies docs/design.md's performance rules to this process: glibc keeps LibTorch's large buffers
// (M_MMAP_THRESHOLD, M_TRIM_THRESHOLD at 1 GiB, one arena for every thread) and torch uses
// `threads` threads. Done once, at the load of this library, with one thread; call it again to
// change the thread count.
void tuneProcess(int threads);

struct ActResult {
  int action = 0;
  bool greedy = false;
  float q_value = 0;          // Q of the chosen action (NaN when a feed-forward network acts randomly)
  std::vector<float> q;       // all Q-values (empty when not computed)
};

class Policy {
 public:
  Policy(const NetworkConfig& config, uint64_t seed);
  ~Policy();

  // Weights exported by DqnLearner::exportPolicy (or a checkpoint's); throws CheckpointError.
  void loadWeights(const std::string& bytes);
  void loadCheckpointWeights(const std::string& checkpoint_path);
  // The weights as a policy file (DqnLearner::exportPolicy's format) of the algorithm named
  // `algorithm`; bfloat16_weights stores them rounded to bfloat16 (half the size, e.g. for git).
  std::string exportWeights(const std::string& algorithm, bool bfloat16_weights = false) const;

  // pixels: input_size^2 * 3 rgb8. Greedy with probability greedy_probability, else uniformly
  // random. A recurrent network runs either way (its state advances); a feed-forward one only for
  // a greedy action.
  ActResult act(const uint8_t* pixels, RecurrentState& state, double greedy_probability, bool noise);

  const NetworkConfig& config() const { return config_; }

 private:
  NetworkConfig config_;
  std::unique_ptr<QNetwork> net_;
  std::mt19937_64 rng_;
};

}  // namespace uav_dqn::learner
