// Offline replay, free of ROS: a policy loaded from a checkpoint evaluated on exactly the recorded
// observations of a run (Experience messages in order): its greedy action and Q-values at every
// step, agreement with the recorded action, and the TD error of its Q-values against the recorded
// rewards, r + gamma * max_a Q(s', a) - Q(s, a_recorded) (no bootstrap after a terminal; bootstrap
// through a truncation, as the learner does). A recurrent policy carries its own state through each
// episode, from zeros at step 0.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "learner/policy.h"

namespace uav_dqn::evaluation {

struct RecordedStep {
  std::string agent;
  uint32_t episode = 0, step = 0;
  double stamp_s = 0;
  const uint8_t* pixels = nullptr;  // input_size^2 rgb8
  int recorded_action = -1;         // -1: the episode's last observation
  int recorded_source = 0;
  float reward = 0;                 // reward received on arriving at this observation
  bool terminal = false;
};

struct ReplayedStep {
  std::string agent;
  uint32_t episode = 0, step = 0;
  double stamp_s = 0;
  int recorded_action = -1, recorded_source = 0, action = 0;
  std::vector<float> q;
  float next_reward = std::nanf("");
  float td_error = std::nanf("");
  bool agrees() const { return action == recorded_action; }
};

class PolicyReplay {
 public:
  PolicyReplay(const learner::LearnerConfig& config, const std::string& checkpoint);  // throws CheckpointError

  // One recorded observation; returns the steps that are now complete (the previous step of the
  // agent, whose TD error needed this one, and this one when it is the episode's last).
  std::vector<ReplayedStep> add(const RecordedStep& s);
  // The steps still waiting for a next observation that will not come (the bag ended).
  std::vector<ReplayedStep> finish();

 private:
  struct Agent {
    learner::RecurrentState state;
    std::optional<ReplayedStep> pending;
  };
  double gamma_;
  learner::Policy policy_;
  std::map<std::string, Agent> agents_;
};

struct ReplaySummary {
  size_t steps = 0, with_action = 0, agreements = 0, with_td = 0;
  size_t greedy = 0, greedy_agreements = 0;  // over the recorded actions of source Action.SOURCE_GREEDY
  double agreement = 0, greedy_agreement = 0, mean_abs_td = 0, mean_max_q = 0;  // NaN: nothing to average
};
ReplaySummary summarizeReplay(const std::vector<ReplayedStep>& steps);

}  // namespace uav_dqn::evaluation
