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

// At least `seconds` of updates of a learner of configuration c, scaled (its torch threads as set there).
inline double steadyUpdatesPerSecond(learner::LearnerConfig c, double seconds) {
  const int period = kScaledTargetPeriod;
  c = steadyStateConfig(c);
  learner::DqnLearner learner(c);
  std::mt19937_64 rng(1);
  std::vector<std::vector<uint8_t>> pool(64, std::vector<uint8_t>(c.network.input_size * c.network.input_size * 3));
  for (auto& px : pool)
    for (auto& v : px) v = static_cast<uint8_t>(rng());
  std::vector<float> h(c.network.lstm_units, 0.1f);
  int64_t i = 0;
  auto observe = [&] {  // episodes of 50 frames, the last a crash
    learner::ObservationRecord o;
    o.episode = static_cast<uint32_t>(i / 50), o.step = static_cast<uint32_t>(i % 50);
    o.pixels = pool[static_cast<size_t>(rng() % pool.size())].data(), o.reward = 0.3f;
    o.action = o.step == 49 ? -1 : static_cast<int>(rng() % static_cast<uint64_t>(c.network.num_actions));
    o.terminal = o.step == 49;
    o.h = h.data(), o.c = h.data();
    learner.observe(o);
    ++i;
  };
  while (i < c.replay.capacity) observe();
  auto step = [&] {
    for (int s = 0; s < c.update.train_interval; ++s) observe();
    learner.update();
  };
  const bool cache = c.update.target_feature_cache;
  for (int u = 0; u < (cache ? period : 1); ++u) step();
  int n = 0;
  const double t0 = secondsNow();
  while (secondsNow() - t0 < seconds || (cache && n % period != 0)) step(), ++n;
  return n / (secondsNow() - t0);
}

}  // namespace uav_dqn::bench
