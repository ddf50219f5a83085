// The actor's decision loop, free of ROS: one observation (image, reward, position) in; the
// action, the Experience of the step and, at an episode's end, its summary out. It holds the
// policy (network with its LSTM state, or a reference policy), the exploration schedule and the
// episode's bookkeeping. The actor node (actor_ros) and pipeline_bench's in-process baseline run
// this same code.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "actor/episode.h"
#include "learner/policy.h"

namespace uav_dqn::actor {

enum class PolicyKind { kNetwork, kRandom, kReference };  // kReference: the caller gives the action

struct ActorConfig {
  PolicyKind kind = PolicyKind::kNetwork;
  bool greedy = false;             // evaluation: always the greedy action
  bool experience = true;          // produce the Experience of every step
  EpisodeLimits limits;
  uint64_t seed = 0;
};

// One step as the actor sees it: the camera image with the reward and position of the same step.
struct Observation {
  uint32_t episode = 0, step = 0;
  const uint8_t* rgb = nullptr;  // rgb8, row stride row_bytes
  size_t rgb_bytes = 0;
  int width = 0, height = 0, row_bytes = 0;
  ImageView depth;   // 32FC1 metres: what a network with depth input (network.input depth, rgbd) also sees
  float reward = 0;  // earned by the previous action (ignored at step 0)
  bool crash = false, collision = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double wall_time_s = 0;
  // kReference, and a network's demonstration episode: the reference rule's action for this observation.
  int reference_action = -1;
};

struct Decision {
  enum class Kind { kIgnore, kAct, kEnd };
  Kind kind = Kind::kIgnore;  // kIgnore: an observation of an episode this actor did not start

  // kAct: the action.
  int action = -1;
  bool greedy = false;
  bool demonstration = false;  // the reference rule's action in a demonstration episode
  float q_value = std::numeric_limits<float>::quiet_NaN();
  double greedy_probability = 0;

  // kAct and kEnd, when ActorConfig::experience: the step's Experience. The frame is the image at
  // the network's input size; the reward is the one that led to this frame (0 at step 0); the
  // state is the LSTM's before this frame (zeros at an episode's start; empty for a feed-forward
  // network).
  bool has_experience = false;
  const std::vector<uint8_t>* frame = nullptr;
  float reward = 0;
  bool terminal = false, truncated = false;
  std::vector<float> h, c;

  // kEnd: how and after what the episode ended.
  EndReason end = EndReason::kNone;
  uint32_t steps = 0;
  double cumulative_reward = 0, distance_m = 0, wall_time_s = 0, time_per_metre_s = 0;
};

class ActorCore {
 public:
  ActorCore(const learner::LearnerConfig& algorithm, const ActorConfig& config);

  // A new episode starts (after a successful reset): the LSTM state returns to zeros and the next
  // step-0 observation opens it. An exploring network's episode is a demonstration, flown by the
  // reference rule, with the algorithm's demonstrations.episode_share (learner::DemonstrationConfig).
  void startEpisode();
  bool demonstrating() const { return demonstrating_; }  // this episode's actions are the rule's
  Decision step(const Observation& obs);  // throws std::invalid_argument for an unusable image

  // Weights from the learner (or a checkpoint's): env_steps is the learner's count when they were
  // exported, so that the schedule continues from it. Throws learner::CheckpointError.
  void loadWeights(const std::string& bytes, uint64_t env_steps);
  void loadCheckpoint(const std::string& path);
  double greedyProbability() const;

  uint64_t iterations() const { return iteration_; }  // actions taken
  // The run's iteration as the learner counts it (every agent's steps, continued by a resume): the
  // latest weights' count plus this actor's actions since; without weights, this actor's actions.
  uint64_t runIterations() const;
  uint32_t episodes() const { return episodes_; }     // episodes ended
  bool hasWeights() const { return have_weights_; }
  uint64_t weightsEnvSteps() const { return weights_env_steps_; }
  const learner::RecurrentState& state() const { return state_; }
  EpisodeLimits& limits() { return config_.limits; }  // this episode's (a validation flight's cap)

 private:
  learner::LearnerConfig algorithm_;
  ActorConfig config_;
  std::unique_ptr<learner::Policy> policy_;  // kNetwork
  std::mt19937_64 rng_;                      // kRandom
  std::mt19937_64 demonstration_rng_;        // which episodes are demonstrations
  bool demonstrating_ = false;
  learner::RecurrentState state_;
  EpisodeTracker tracker_;
  bool in_episode_ = false, have_weights_ = false;
  uint64_t iteration_ = 0, weights_env_steps_ = 0, iteration_at_weights_ = 0;
  uint32_t episodes_ = 0;
  std::vector<uint8_t> pixels_;
};

}  // namespace uav_dqn::actor
