// The learner's own updates per second in the steady state of a training, scaled down (used by
// learner_bench and pipeline_bench, so that both measure the same thing): new frames arrive at
// the preset's train_interval per update, and the replay and the target interval shrink together
// (to 100 updates, steadyStateConfig), so that a frame is sampled as often per target copy and the
// replay renews as much of itself between copies as in the preset (10,000 frames, 2000 updates):
// the target-feature cache reuses what it would in a training. With the cache the timing starts at
// a target copy, after one warm period, and covers whole periods. pipeline_bench runs its pipeline
// on the same scaled configuration: a short run of the preset itself stays inside its first target
// period, where the cache is never cleared and reuses more than over a training's whole periods
// (an improved training on compact_living_room: 87 % on average, its 5-s windows 28-98 %).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "learner/dqn.h"

namespace uav_dqn::bench {

inline double secondsNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr int kScaledTargetPeriod = 100;  // updates

// c with the target interval at kScaledTargetPeriod and the replay shrunk by the same factor (at
// least 200 frames); a configuration already scaled is returned unchanged.
inline learner::LearnerConfig steadyStateConfig(learner::LearnerConfig c) {
  c.replay.capacity = std::max<int>(200, static_cast<int>(std::lround(c.replay.capacity * static_cast<double>(kScaledTargetPeriod) /
                                                                       c.update.target_update_interval)));
  c.update.target_update_interval = kScaledTargetPeriod;
  return c;
}

// A learner of configuration c, scaled (steadyStateConfig) and brought into its steady state:
// its replay full, with the cache one target period done. run() adds at least `seconds` of
// updates to its timing (with the cache, whole target periods), so that several configurations
// can be timed in turns: a machine that slows down or speeds up during a benchmark then affects
// each of them alike.
class SteadyLearner {
 public:
  // scaled = false keeps the configuration's own replay and target interval (learner_bench's
  // checkpoint, which needs the full replay).
  explicit SteadyLearner(const learner::LearnerConfig& config, bool scaled = true)
      : c_(scaled ? steadyStateConfig(config) : config),
        learner_(c_),
        pool_(64, std::vector<uint8_t>(static_cast<size_t>(c_.network.input_size) * c_.network.input_size * 3)),
        h_(static_cast<size_t>(c_.network.lstm_units), 0.1f) {
    for (auto& px : pool_)
      for (auto& v : px) v = static_cast<uint8_t>(rng_());
    while (i_ < c_.replay.capacity) observe();
    for (int u = 0; u < (cached() ? kScaledTargetPeriod : 1); ++u) step();
  }

  void run(double seconds) {
    int n = 0;
    const double t0 = secondsNow();
    while (secondsNow() - t0 < seconds || (cached() && n % kScaledTargetPeriod != 0)) step(), ++n;
    seconds_ += secondsNow() - t0, updates_ += n;
  }
  double updatesPerSecond() const { return seconds_ > 0 ? updates_ / seconds_ : 0.0; }
  learner::DqnLearner& learner() { return learner_; }

 private:
  bool cached() const { return c_.update.target_feature_cache; }
  void observe() {  // episodes of 50 frames, the last a crash
    learner::ObservationRecord o;
    o.episode = static_cast<uint32_t>(i_ / 50), o.step = static_cast<uint32_t>(i_ % 50);
    o.pixels = pool_[static_cast<size_t>(rng_() % pool_.size())].data(), o.reward = 0.3f;
    o.action = o.step == 49 ? -1 : static_cast<int>(rng_() % static_cast<uint64_t>(c_.network.num_actions));
    o.terminal = o.step == 49;
    o.h = h_.data(), o.c = h_.data();
    learner_.observe(o);
    ++i_;
  }
  void step() {  // new frames at the preset's train_interval per update
    for (int s = 0; s < c_.update.train_interval; ++s) observe();
    learner_.update();
  }

  learner::LearnerConfig c_;
  learner::DqnLearner learner_;
  std::mt19937_64 rng_{1};
  std::vector<std::vector<uint8_t>> pool_;
  std::vector<float> h_;
  int64_t i_ = 0, updates_ = 0;
  double seconds_ = 0;
};

// At least `seconds` of updates of a learner of configuration c, scaled (its torch threads as set there).
inline double steadyUpdatesPerSecond(const learner::LearnerConfig& c, double seconds) {
  SteadyLearner learner(c);
  learner.run(seconds);
  return learner.updatesPerSecond();
}

}  // namespace uav_dqn::bench
