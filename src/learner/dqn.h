// Double DQN learner (traditional and improved), free of ROS; what acts is learner/policy.h. The
// networks and the optimizer stay in dqn.cpp (learner/network.h): a file that trains through this
// header compiles without <torch/torch.h>.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "learner/backend.h"
#include "learner/config.h"
#include "learner/policy.h"
#include "learner/replay.h"

namespace uav_dqn::learner {

struct UpdateStats {
  double loss = 0, mean_q = 0, max_q = 0, mean_abs_td = 0, beta = 1;
  double feature_std = 0;  // std of the backbone's features on the batch (the noise's unit)
  bool noise = false;      // the feature noise was on
  std::vector<size_t> sampled_slots;  // the replay slots the batch started from (their priorities were updated)
  // Frames the target network saw, and those its backbone computed (the rest came from the
  // target-feature cache).
  int64_t target_frames = 0, target_frames_computed = 0;
  // Demonstrations (DemonstrationConfig): their share of the batch's transitions and the
  // large-margin loss (its weight applied; included in loss).
  double demonstration_share = 0, margin_loss = 0;
};

// The loss of an update: per transition MSE (Eq. 4) or Huber, averaged over each sample's valid
// transitions, weighted by the samples' importance-sampling weights (Eq. 8), averaged over the
// batch. q_sa, targets, valid: [K, N]; weights: [N].
at::Tensor weightedLoss(const at::Tensor& q_sa, const at::Tensor& targets, const at::Tensor& valid,
                        const at::Tensor& weights, bool huber);

// DQfD's large-margin loss (DemonstrationConfig): per transition whose action a_E was a
// demonstration, max_a [Q(s, a) + margin * (a != a_E)] - Q(s, a_E) (0 once a_E leads every other
// action by the margin), averaged over each sample's valid transitions and weighted as
// weightedLoss is. q: [K, N, A]; actions, demonstrations, valid: [K, N]; weights: [N].
at::Tensor marginLoss(const at::Tensor& q, const at::Tensor& actions, const at::Tensor& demonstrations,
                      const at::Tensor& valid, const at::Tensor& weights, double margin);

// The replay's layout for a configuration: the configured sequences for a recurrent network, and
// chains of update.n_step transitions (the n-step return) for a non-recurrent one.
ReplayConfig replayLayout(const LearnerConfig& config);

class DqnLearner {
 public:
  explicit DqnLearner(const LearnerConfig& config);  // throws ConfigError
  ~DqnLearner();

  // One observation from an actor (see ReplayBuffer::add).
  void observe(const ObservationRecord& obs);
  bool ready() const;     // the replay holds at least a batch of complete transitions
  UpdateStats update();   // one gradient step; throws std::logic_error when not ready

  int64_t updates() const { return updates_; }
  int64_t envSteps() const { return env_steps_; }  // transitions received
  // Episodes finished, as the caller counts them (the ROS learner: EpisodeStats of every agent);
  // from any thread. In the checkpoint, so that a resumed run's count goes on.
  void countEpisode() { ++episodes_; }
  int64_t episodes() const { return episodes_; }
  double greedyProbability() const { return learner::greedyProbability(config_.exploration, env_steps_); }
  double beta() const;
  const LearnerConfig& config() const { return config_; }
  const ReplayBuffer& replay() const { return *replay_; }
  Precision precision() const;  // what the networks compute in
  QNetwork& online();           // include learner/network.h to use it

  // The online network for acting alone: a LibTorch archive of its weights and its signature;
  // bfloat16_weights stores them rounded to bfloat16 (half the size, e.g. for git).
  std::string exportPolicy(bool bfloat16_weights = false) const;

  // One file, written atomically (temporary file, fsync, rename). with_replay adds the buffer.
  // saveCheckpoint = writeCheckpointFile(path, checkpointBytes(with_replay)) (checkpoint_file.h):
  // the two halves apart let a caller write the bytes on another thread while the learner goes on.
  void saveCheckpoint(const std::string& path, bool with_replay) const;
  std::string checkpointBytes(bool with_replay) const;  // the whole checkpoint, in memory
  void loadCheckpoint(const std::string& path);  // throws CheckpointError; all or nothing

 private:
  struct Nets;  // the online and target networks and the optimizer
  LearnerConfig config_;
  std::unique_ptr<Nets> nets_;
  std::unique_ptr<ReplayBuffer> replay_;
  std::mt19937_64 rng_;
  int64_t updates_ = 0, env_steps_ = 0;
  std::atomic<int64_t> episodes_{0};
};

}  // namespace uav_dqn::learner
