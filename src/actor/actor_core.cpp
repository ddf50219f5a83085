#include "actor/actor_core.h"

#include <limits>
#include <stdexcept>

namespace uav_dqn::actor {

ActorCore::ActorCore(const learner::LearnerConfig& algorithm, const ActorConfig& config)
    : algorithm_(algorithm),
      config_(config),
      rng_(config.seed * 104729 + 3),
      demonstration_rng_(config.seed * 6151 + 11) {
  if (config_.kind == PolicyKind::kNetwork)
    policy_ = std::make_unique<learner::Policy>(algorithm_.network, config_.seed * 7919 + 17);
}

void ActorCore::startEpisode() {
  state_ = learner::RecurrentState{};
  in_episode_ = false;
  const learner::DemonstrationConfig& demo = algorithm_.demonstrations;
  demonstrating_ = false;
  if (policy_ && !config_.greedy && demo.on() && (demo.until == 0 || static_cast<int64_t>(runIterations()) < demo.until))
    demonstrating_ = std::uniform_real_distribution<double>(0.0, 1.0)(demonstration_rng_) < demo.episode_share;
}

void ActorCore::loadWeights(const std::string& bytes, uint64_t env_steps) {
  if (!policy_) throw std::logic_error("actor: a reference policy takes no weights");
  policy_->loadWeights(bytes);
  weights_env_steps_ = env_steps;
  iteration_at_weights_ = iteration_;
  have_weights_ = true;
}

void ActorCore::loadCheckpoint(const std::string& path) {
  if (!policy_) throw std::logic_error("actor: a reference policy takes no checkpoint");
  policy_->loadCheckpointWeights(path);
  have_weights_ = true;
}

uint64_t ActorCore::runIterations() const {
  return have_weights_ ? weights_env_steps_ + (iteration_ - iteration_at_weights_) : iteration_;
}

double ActorCore::greedyProbability() const {
  if (config_.greedy) return 1.0;
  return learner::greedyProbability(algorithm_.exploration, static_cast<int64_t>(runIterations()));
}

Decision ActorCore::step(const Observation& o) {
  Decision d;
  if (o.step == 0) {
    tracker_.start(o.episode, o.position, o.wall_time_s);
    in_episode_ = true;
  } else if (!in_episode_ || o.episode != tracker_.episode()) {
    return d;  // an observation of an episode this actor did not start (e.g. before its reset)
  }
  if (o.step > 0) d.end = tracker_.observe(o.reward, o.crash, o.collision, o.position, config_.limits);

  if (policy_ || config_.experience)  // the network's input; a reference policy alone needs none
    networkInput(algorithm_.network, ImageView{o.rgb, o.rgb_bytes, o.width, o.height, o.row_bytes}, o.depth, pixels_);
  d.greedy_probability = greedyProbability();
  if (config_.experience) {
    d.has_experience = true;
    d.frame = &pixels_;
    d.reward = o.step == 0 ? 0.0f : o.reward;
    d.terminal = d.end == EndReason::kCrash || d.end == EndReason::kCollision;
    d.truncated = d.end == EndReason::kTimeout || d.end == EndReason::kDistance;
    if (policy_ && algorithm_.network.recurrent) {
      const size_t units = static_cast<size_t>(algorithm_.network.lstm_units);
      if (state_.defined()) {
        const at::Tensor h = state_.h.flatten().contiguous(), c = state_.c.flatten().contiguous();
        d.h.assign(h.data_ptr<float>(), h.data_ptr<float>() + h.numel());
        d.c.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
      } else {
        d.h.assign(units, 0.0f);
        d.c.assign(units, 0.0f);
      }
    }
  }

  if (d.end != EndReason::kNone) {
    d.kind = Decision::Kind::kEnd;
    d.steps = tracker_.steps();
    d.cumulative_reward = tracker_.cumulativeReward();
    d.distance_m = tracker_.distance();
    d.wall_time_s = tracker_.wallTime(o.wall_time_s);
    d.time_per_metre_s = tracker_.timePerMetre(o.wall_time_s);
    ++episodes_;
    in_episode_ = false;
    return d;
  }

  d.kind = Decision::Kind::kAct;
  if (policy_) {
    const bool noise = algorithm_.network.noise_when_acting && !config_.greedy &&
                       static_cast<int64_t>(weights_env_steps_) < algorithm_.network.feature_noise_until;
    // In a demonstration the network still sees every frame: its LSTM state, stored with each
    // step, is the one the learner's sequences start from.
    const learner::ActResult a = policy_->act(pixels_.data(), state_, d.greedy_probability, noise);
    d.action = a.action, d.greedy = a.greedy, d.q_value = a.q_value;
    if (demonstrating_) {
      if (o.reference_action < 0 || o.reference_action >= algorithm_.network.num_actions)
        throw std::invalid_argument("demonstration: the rule's action " + std::to_string(o.reference_action) +
                                    " is out of range");
      d.action = o.reference_action, d.greedy = false, d.demonstration = true;
      d.q_value = a.q.empty() ? std::numeric_limits<float>::quiet_NaN() : a.q[static_cast<size_t>(d.action)];
    }
  } else if (config_.kind == PolicyKind::kRandom) {
    d.action = std::uniform_int_distribution<int>(0, algorithm_.network.num_actions - 1)(rng_);
  } else {
    if (o.reference_action < 0 || o.reference_action >= algorithm_.network.num_actions)
      throw std::invalid_argument("reference action " + std::to_string(o.reference_action) + " is out of range");
    d.action = o.reference_action;
  }
  ++iteration_;
  return d;
}

}  // namespace uav_dqn::actor
