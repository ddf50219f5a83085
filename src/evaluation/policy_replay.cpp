#include "evaluation/policy_replay.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uav_dqn::evaluation {

namespace {
constexpr int kSourceGreedy = 1;  // Action.SOURCE_GREEDY (this core is free of the generated messages)
}  // namespace

PolicyReplay::PolicyReplay(const learner::LearnerConfig& config, const std::string& checkpoint)
    : gamma_(config.update.gamma), policy_(config.network, 0) {
  policy_.loadCheckpointWeights(checkpoint);
}

std::vector<ReplayedStep> PolicyReplay::add(const RecordedStep& s) {
  std::vector<ReplayedStep> done;
  Agent& a = agents_[s.agent];
  if (a.pending && (a.pending->episode != s.episode || a.pending->step + 1 != s.step)) {
    done.push_back(*a.pending);  // its next observation is not in the bag: no TD error
    a.pending.reset();
  }
  if (s.step == 0) a.state = learner::RecurrentState{};
  const learner::ActResult act = policy_.act(s.pixels, a.state, 1.0, false);
  const float max_q = *std::max_element(act.q.begin(), act.q.end());
  if (a.pending) {
    ReplayedStep& p = *a.pending;
    p.next_reward = s.reward;
    if (p.recorded_action >= 0 && p.recorded_action < static_cast<int>(p.q.size()))
      p.td_error = static_cast<float>(s.reward + (s.terminal ? 0.0 : gamma_ * max_q) - p.q[p.recorded_action]);
    done.push_back(p);
    a.pending.reset();
  }
  ReplayedStep r;
  r.agent = s.agent, r.episode = s.episode, r.step = s.step, r.stamp_s = s.stamp_s;
  r.recorded_action = s.recorded_action, r.recorded_source = s.recorded_source;
  r.action = act.action, r.q = act.q;
  if (s.recorded_action < 0) done.push_back(r);  // the episode's last observation
  else a.pending = r;
  return done;
}

std::vector<ReplayedStep> PolicyReplay::finish() {
  std::vector<ReplayedStep> done;
  for (auto& [name, a] : agents_)
    if (a.pending) done.push_back(*a.pending), a.pending.reset();
  return done;
}

ReplaySummary summarizeReplay(const std::vector<ReplayedStep>& steps) {
  ReplaySummary s;
  double td = 0, q = 0;
  for (const ReplayedStep& r : steps) {
    ++s.steps;
    q += *std::max_element(r.q.begin(), r.q.end());
    if (r.recorded_action >= 0) ++s.with_action, s.agreements += r.agrees();
    if (r.recorded_action >= 0 && r.recorded_source == kSourceGreedy) ++s.greedy, s.greedy_agreements += r.agrees();
    if (std::isfinite(r.td_error)) ++s.with_td, td += std::abs(r.td_error);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.agreement = s.with_action ? static_cast<double>(s.agreements) / s.with_action : nan;
  s.greedy_agreement = s.greedy ? static_cast<double>(s.greedy_agreements) / s.greedy : nan;
  s.mean_abs_td = s.with_td ? td / s.with_td : nan;
  s.mean_max_q = s.steps ? q / s.steps : nan;
  return s;
}

}  // namespace uav_dqn::evaluation
