// Learner core without networks: sum tree, schedules, configuration files, replay sequences, the
// progress line.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "learner/config.h"
#include "learner/progress.h"
#include "learner/replay.h"
#include "learner/sum_tree.h"

using namespace uav_dqn::learner;

TEST(SumTree, ExactPrefixQueries) {
  SumTree t(5);
  const double p[5] = {1, 2, 0, 3, 4};  // leaf 2 is empty and must never be found
  for (int i = 0; i < 5; ++i) t.set(i, p[i]);
  EXPECT_DOUBLE_EQ(t.total(), 10);
  EXPECT_DOUBLE_EQ(t.max(), 4);
  EXPECT_EQ(t.nonZero(), 4u);
  EXPECT_EQ(t.find(0.0), 0u);
  EXPECT_EQ(t.find(0.999), 0u);
  EXPECT_EQ(t.find(1.0), 1u);
  EXPECT_EQ(t.find(2.999), 1u);
  EXPECT_EQ(t.find(3.0), 3u);  // skips the empty leaf 2
  EXPECT_EQ(t.find(5.999), 3u);
  EXPECT_EQ(t.find(6.0), 4u);
  EXPECT_EQ(t.find(9.999), 4u);
  EXPECT_EQ(t.find(10.0), 4u);  // the upper edge stays on a non-empty leaf
  EXPECT_THROW(t.set(5, 1.0), std::out_of_range);
  EXPECT_THROW(t.set(0, -1.0), std::invalid_argument);
  EXPECT_THROW(t.set(0, NAN), std::invalid_argument);
}

TEST(SumTree, StaysExactAfterMillionsOfUpdates) {
  const size_t n = 1000;
  SumTree t(n);
  std::vector<double> p(n, 0.0);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 2'000'000; ++k) {
    const size_t i = rng() % n;
    p[i] = u(rng) < 0.05 ? 0.0 : std::pow(u(rng), 3) * 1e3;  // wide range, many zeros
    t.set(i, p[i]);
  }
  const double exact = std::accumulate(p.begin(), p.end(), 0.0);
  EXPECT_NEAR(t.total(), exact, 1e-9 * exact);
  // find agrees with a linear prefix scan.
  for (int k = 0; k < 2000; ++k) {
    const double x = u(rng) * exact;
    double prefix = 0;
    size_t want = 0;
    for (size_t i = 0; i < n; ++i) {
      if (p[i] > 0 && x < prefix + p[i]) { want = i; break; }
      prefix += p[i];
    }
    const size_t got = t.find(x);
    if (got != want) {  // only at a boundary within rounding
      double pre = 0;
      for (size_t i = 0; i < got; ++i) pre += p[i];
      EXPECT_NEAR(pre, x, 1e-6 * exact) << "find(" << x << ") = " << got << ", want " << want;
    }
  }
}

TEST(Schedules, DynamicEq6AndLinear) {
  ExplorationConfig c;
  c.eps_min = 0.1, c.eps_max = 0.9, c.alpha = 4.6, c.beta = 1.0, c.wait_before_train = 100, c.saturation = 1100;
  EXPECT_EQ(greedyProbability(c, 0), 0.0);   // before w: every action random
  EXPECT_EQ(greedyProbability(c, 99), 0.0);
  EXPECT_DOUBLE_EQ(greedyProbability(c, 100), 0.1);  // eps_min at w
  // Eq. 6 at t = w + (b - w) / 2: eps_min + (eps_max - eps_min)(1 - exp(-alpha * 0.5^beta)).
  EXPECT_NEAR(greedyProbability(c, 600), 0.1 + 0.8 * (1 - std::exp(-2.3)), 1e-12);
  double last = 0;
  for (int64_t t = 100; t < 5000; t += 7) {
    const double e = greedyProbability(c, t);
    EXPECT_GE(e, last);
    EXPECT_LE(e, c.eps_max);
    last = e;
  }
  EXPECT_GT(greedyProbability(c, 1100), 0.1 + 0.8 * 0.98);  // approaching eps_max after b
  EXPECT_LE(greedyProbability(c, 100000), 0.9);
  c.beta = 2.0;
  EXPECT_NEAR(greedyProbability(c, 600), 0.1 + 0.8 * (1 - std::exp(-4.6 * 0.25)), 1e-12);
  c.schedule = ExplorationConfig::Schedule::kLinear;
  EXPECT_EQ(greedyProbability(c, 50), 0.0);
  EXPECT_DOUBLE_EQ(greedyProbability(c, 100), 0.1);
  EXPECT_NEAR(greedyProbability(c, 600), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(greedyProbability(c, 1100), 0.9);
  EXPECT_DOUBLE_EQ(greedyProbability(c, 9999), 0.9);
  ReplayConfig r;
  r.beta0 = 0.4, r.beta_anneal_updates = 100;
  EXPECT_DOUBLE_EQ(importanceBeta(r, 0), 0.4);
  EXPECT_NEAR(importanceBeta(r, 50), 0.7, 1e-12);
  EXPECT_DOUBLE_EQ(importanceBeta(r, 500), 1.0);
}

namespace {
// The error parsing YAML gives, or "(no error)".
std::string configError(const std::string& yaml) {
  try {
    parseLearnerConfig(yaml, "a.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(Config, PresetsLoadAndTyposAreErrors) {
  const std::string dir = std::string(UAV_DQN_SOURCE_DIR) + "/config/algorithms/";
  const LearnerConfig improved = loadLearnerConfig(dir + "improved.yaml");
  const LearnerConfig traditional = loadLearnerConfig(dir + "traditional.yaml");
  EXPECT_TRUE(improved.network.recurrent);
  EXPECT_TRUE(improved.replay.prioritized);
  EXPECT_EQ(improved.exploration.schedule, ExplorationConfig::Schedule::kDynamic);
  EXPECT_FALSE(traditional.network.recurrent);
  EXPECT_FALSE(traditional.replay.prioritized);
  EXPECT_EQ(traditional.exploration.schedule, ExplorationConfig::Schedule::kLinear);
  EXPECT_EQ(parseLearnerConfig(toYaml(improved), "x").network.signature(), improved.network.signature());
  // The run's algorithm.yaml is the configuration, every number exact (pipeline_bench compares them).
  for (const char* preset : {"improved", "traditional", "tuned"}) {
    const LearnerConfig c = loadLearnerConfig(dir + preset + ".yaml");
    EXPECT_EQ(toYaml(parseLearnerConfig(toYaml(c), "x")), toYaml(c)) << preset;
  }
  // Each ablation is the traditional preset with exactly one improvement of the improved one.
  auto improvements = [](const LearnerConfig& c) {
    return std::vector<bool>{c.network.feature_noise_std > 0, c.network.recurrent, c.replay.prioritized,
                             c.exploration.schedule == ExplorationConfig::Schedule::kDynamic};
  };
  EXPECT_EQ(improvements(improved), (std::vector<bool>{true, true, true, true}));
  EXPECT_EQ(improvements(traditional), (std::vector<bool>{false, false, false, false}));
  const char* ablations[] = {"plus_feature_noise", "plus_lstm", "plus_prioritized", "plus_dynamic_exploration"};
  for (int i = 0; i < 4; ++i) {
    const LearnerConfig a = loadLearnerConfig(dir + "ablations/" + ablations[i] + ".yaml");
    std::vector<bool> expected(4, false);
    expected[i] = true;
    EXPECT_EQ(improvements(a), expected) << ablations[i];
    if (a.network.recurrent)  // the LSTM improvement includes how it is trained
      EXPECT_EQ(std::make_tuple(a.replay.sequence_length, a.replay.burn_in, a.update.batch_size),
                std::make_tuple(improved.replay.sequence_length, improved.replay.burn_in, improved.update.batch_size));
    EXPECT_EQ(a.name, ablations[i]);
  }
  EXPECT_NE(configError("replay: {capacty: 10}").find("unknown key 'capacty'"), std::string::npos);
  EXPECT_NE(configError("bogus: 1").find("unknown key 'bogus'"), std::string::npos);
  EXPECT_NE(configError("update: {gamma: 1.5}").find("update.gamma"), std::string::npos);
  EXPECT_NE(configError("update: {gamma: abc}").find("wrong type"), std::string::npos);
  EXPECT_NE(configError("exploration: {schedule: cosine}").find("dynamic or linear"), std::string::npos);
  EXPECT_NE(configError("network: {recurrent: false}\nreplay: {sequence_length: 4}").find("need network.recurrent"),
            std::string::npos);
  EXPECT_NE(configError("[1, 2").find("invalid YAML"), std::string::npos);
  EXPECT_THROW(loadLearnerConfig("/nonexistent.yaml"), ConfigError);
}

TEST(Config, DemonstrationsAreOffInThePapersPresetsAndReadStrictly) {
  const std::string dir = std::string(UAV_DQN_SOURCE_DIR) + "/config/algorithms/";
  for (const char* preset : {"improved", "traditional", "tuned", "ablations/improved_depth"})
    EXPECT_FALSE(loadLearnerConfig(dir + preset + ".yaml").demonstrations.on()) << preset;
  const LearnerConfig d = loadLearnerConfig(dir + "ablations/improved_depth_dqfd.yaml");
  EXPECT_TRUE(d.demonstrations.on());
  // improved_depth with demonstrations and nothing else.
  LearnerConfig same = d;
  same.name = "improved_depth", same.demonstrations = DemonstrationConfig{};
  EXPECT_EQ(toYaml(same), toYaml(loadLearnerConfig(dir + "ablations/improved_depth.yaml")));
  // The no-data channel's ablation: improved_depth with it and nothing else.
  LearnerConfig valid = loadLearnerConfig(dir + "ablations/improved_depth_valid.yaml");
  EXPECT_TRUE(valid.network.depth_valid_channel);
  EXPECT_EQ(toYaml(parseLearnerConfig(toYaml(valid), "x")), toYaml(valid));
  valid.name = "improved_depth", valid.network.depth_valid_channel = false;
  EXPECT_EQ(toYaml(valid), toYaml(loadLearnerConfig(dir + "ablations/improved_depth.yaml")));
  EXPECT_NE(configError("network: {input: rgb, depth_valid_channel: true}").find("depth_valid_channel"), std::string::npos);
  // The replay's ablation: improved_depth with ten times its capacity and nothing else.
  LearnerConfig large = loadLearnerConfig(dir + "ablations/improved_depth_replay.yaml");
  EXPECT_EQ(large.replay.capacity, 100000);
  large.name = "improved_depth", large.replay.capacity = 10000;
  EXPECT_EQ(toYaml(large), toYaml(loadLearnerConfig(dir + "ablations/improved_depth.yaml")));
  const LearnerConfig c = parseLearnerConfig("demonstrations: {episode_share: 0.25, until: 1000, margin: 0.5, weight: 2}", "x");
  EXPECT_DOUBLE_EQ(c.demonstrations.episode_share, 0.25);
  EXPECT_EQ(c.demonstrations.until, 1000);
  EXPECT_DOUBLE_EQ(c.demonstrations.margin, 0.5);
  EXPECT_DOUBLE_EQ(c.demonstrations.weight, 2.0);
  EXPECT_EQ(toYaml(parseLearnerConfig(toYaml(c), "x")), toYaml(c));
  EXPECT_NE(configError("demonstrations: {share: 0.2}").find("unknown key 'share'"), std::string::npos);
  EXPECT_NE(configError("demonstrations: {episode_share: 1.5}").find("demonstrations.episode_share"), std::string::npos);
  EXPECT_NE(configError("demonstrations: {episode_share: -0.1}").find("demonstrations.episode_share"), std::string::npos);
  EXPECT_NE(configError("demonstrations: {margin: -1}").find("demonstrations.margin"), std::string::npos);
  EXPECT_NE(configError("demonstrations: {weight: .nan}").find("demonstrations.weight"), std::string::npos);
  EXPECT_NE(configError("demonstrations: {until: -5}").find("demonstrations.until"), std::string::npos);
}

namespace {

// Frames that say where they come from: pixel 0 = agent, 1 = episode, 2 = step.
struct Source {
  std::vector<uint8_t> pixels = std::vector<uint8_t>(12, 0);
  ObservationRecord record(int agent, uint32_t episode, uint32_t step, int action, float reward, bool terminal,
                           bool truncated = false) {
    pixels[0] = static_cast<uint8_t>(agent), pixels[1] = static_cast<uint8_t>(episode), pixels[2] = static_cast<uint8_t>(step);
    ObservationRecord o;
    o.agent = agent, o.episode = episode, o.step = step, o.pixels = pixels.data(), o.reward = reward;
    o.terminal = terminal, o.truncated = truncated, o.action = action;
    return o;
  }
};

}  // namespace

TEST(Replay, SequencesNeverCrossAnEpisodesEnd) {
  ReplayConfig c;
  c.capacity = 64, c.sequence_length = 4, c.burn_in = 2, c.prioritized = true, c.stored_state = false;
  ReplayBuffer r(c, 12, 0);
  Source s;
  std::mt19937_64 rng(5);
  // Two agents, interleaved; episodes of random length ending in a crash or a time limit.
  uint32_t ep[2] = {1, 1}, step[2] = {0, 0};
  std::vector<std::vector<uint8_t>> in_slot(64);  // what add() says each slot holds now
  for (int k = 0; k < 300; ++k) {
    const int a = static_cast<int>(rng() % 2);
    const bool end = step[a] > 0 && rng() % 5 == 0;
    const bool crash = end && rng() % 2 == 0;
    const size_t slot = r.add(s.record(a, ep[a], step[a], end ? -1 : static_cast<int>(rng() % 3),
                                       step[a] == 0 ? 0.f : (crash ? -1.f : 0.5f), crash, end && !crash));
    ASSERT_LT(slot, in_slot.size());
    in_slot[slot] = s.pixels;
    if (end) ++ep[a], step[a] = 0;
    else ++step[a];
  }
  ASSERT_GT(r.transitions(), 0u);
  for (int draw = 0; draw < 200; ++draw) {
    const SequenceBatch b = r.sample(8, 0.5, rng);
    for (int i = 0; i < b.n; ++i) {
      auto frame = [&](int t) { return &b.frames[(static_cast<size_t>(t) * b.n + i) * 12]; };
      int first = 0;
      while (first <= b.burn_in && !b.reset[static_cast<size_t>(first) * b.n + i]) ++first;
      ASSERT_LE(first, b.burn_in) << "no reset frame in the burn-in of sample " << i;
      const uint8_t* f0 = frame(first);
      int len = 0;
      for (int k = 0; k < b.length; ++k) len += b.mask[static_cast<size_t>(k) * b.n + i] > 0;
      ASSERT_GE(len, 1);
      // Each frame names the slot it was copied from (the target-feature cache is keyed by it).
      for (int t = 0; t < b.time; ++t)
        EXPECT_EQ(std::vector<uint8_t>(frame(t), frame(t) + 12), in_slot.at(b.slots[static_cast<size_t>(t) * b.n + i]))
            << "frame " << t << " of sample " << i;
      // Every frame from the reset to the sequence's end: one agent, one episode, consecutive steps.
      for (int t = first; t <= b.burn_in + len; ++t) {
        EXPECT_EQ(frame(t)[0], f0[0]);
        EXPECT_EQ(frame(t)[1], f0[1]) << "crossed an episode";
        EXPECT_EQ(frame(t)[2], f0[2] + (t - first));
      }
      for (int k = 0; k < len; ++k) {
        const size_t idx = static_cast<size_t>(k) * b.n + i;
        // Only the last transition may end the episode; a truncation never counts as terminal.
        if (k < len - 1) {
          EXPECT_EQ(b.terminals[idx], 0.f);
        }
        EXPECT_EQ(b.terminals[idx] > 0, b.rewards[idx] < 0);
      }
    }
  }
}

TEST(Replay, PriorityProportionalSamplingAndIsWeights) {
  ReplayConfig c;
  c.capacity = 32, c.alpha = 0.7, c.prioritized = true, c.priority_floor = 1e-6;
  ReplayBuffer r(c, 12, 0);
  Source s;
  const int K = 10;  // ten one-step episodes -> ten transitions
  for (int e = 0; e < K; ++e) {
    r.add(s.record(0, e, 0, 1, 0.f, false));
    r.add(s.record(0, e, 1, -1, 1.f, true));
  }
  ASSERT_EQ(r.transitions(), static_cast<size_t>(K));
  // Give the transitions |TD| 1..10.
  std::mt19937_64 rng(11);
  SequenceBatch first = r.sample(K, 1.0, rng);
  std::vector<size_t> starts;
  std::vector<double> td;
  std::map<size_t, double> expected;
  double norm = 0;
  for (size_t slot = 0; slot < 2 * K; slot += 2) {
    starts.push_back(slot);
    td.push_back(1.0 + slot / 2);
    expected[slot] = std::pow(td.back() + 1e-6, 0.7);
    norm += expected[slot];
  }
  r.updatePriorities(starts, td);
  for (auto& [slot, p] : expected) p /= norm;
  // Chi-square of 50 000 draws against P(i) = p_i^alpha / sum p^alpha (Eq. 7), 9 degrees of
  // freedom: the 0.1 % critical value is 27.88.
  std::map<size_t, int> counts;
  const int batches = 2500, n = 20;
  for (int k = 0; k < batches; ++k) {
    const SequenceBatch b = r.sample(n, 0.5, rng);
    for (int i = 0; i < n; ++i) {
      ++counts[b.starts[i]];
      EXPECT_NEAR(b.probabilities[i], expected[b.starts[i]], 1e-9);
    }
    // Eq. 8 weights, normalised by the batch maximum.
    double wmax = 0;
    for (int i = 0; i < n; ++i) wmax = std::max(wmax, std::pow(K * b.probabilities[i], -0.5));
    for (int i = 0; i < n; ++i) EXPECT_NEAR(b.weights[i], std::pow(K * b.probabilities[i], -0.5) / wmax, 1e-5);
  }
  double chi2 = 0;
  for (const auto& [slot, p] : expected) {
    const double e = p * batches * n;
    chi2 += std::pow(counts[slot] - e, 2) / e;
  }
  EXPECT_LT(chi2, 27.88);
  (void)first;
}

TEST(Replay, OverwriteCutsLinksAndUniformWeightsAreOne) {
  ReplayConfig c;
  c.capacity = 8, c.prioritized = false, c.sequence_length = 1;
  ReplayBuffer r(c, 12, 0);
  Source s;
  for (uint32_t step = 0; step < 30; ++step) r.add(s.record(0, 1, step, 0, 0.1f, false));
  EXPECT_EQ(r.size(), 8u);
  EXPECT_EQ(r.transitions(), 7u);  // the newest frame has no successor yet
  std::mt19937_64 rng(2);
  for (int k = 0; k < 50; ++k) {
    const SequenceBatch b = r.sample(4, 0.4, rng);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(b.weights[i], 1.0f);
      EXPECT_EQ(b.frames[(static_cast<size_t>(1) * 4 + i) * 12 + 2], b.frames[static_cast<size_t>(i) * 12 + 2] + 1);
      EXPECT_GE(b.frames[static_cast<size_t>(i) * 12 + 2], 22);  // only the frames still stored
    }
  }
  // Round trip through serialize.
  ReplayBuffer copy(c, 12, 0);
  copy.deserialize(r.serialize());
  EXPECT_EQ(copy.transitions(), r.transitions());
  ReplayConfig other = c;
  other.capacity = 9;
  ReplayBuffer wrong(other, 12, 0);
  EXPECT_THROW(wrong.deserialize(r.serialize()), std::runtime_error);
  EXPECT_THROW(wrong.deserialize("garbage"), std::runtime_error);
}

// A checkpoint's replay is the replay: a buffer loaded from serialize() samples what the original
// samples, field by field (stored states with h and c apart, priorities, links, marks), and goes on
// alike after both take the same new frames (the ring's head and each agent's last slot).
TEST(Replay, ALoadedBufferSamplesWhatTheOriginalSamples) {
  ReplayConfig c;
  c.capacity = 48, c.sequence_length = 3, c.burn_in = 2, c.prioritized = true, c.stored_state = true;
  constexpr int kState = 3;
  ReplayBuffer r(c, 12, kState);
  Source s;
  std::mt19937_64 rng(7);
  uint32_t ep[2] = {1, 1}, step[2] = {0, 0};
  auto add = [&](ReplayBuffer& buffer, std::mt19937_64& g) {
    const int a = static_cast<int>(g() % 2);
    const bool end = step[a] > 0 && g() % 6 == 0, crash = end && g() % 2 == 0;
    ObservationRecord o = s.record(a, ep[a], step[a], end ? -1 : static_cast<int>(g() % 5),
                                   static_cast<float>(g() % 100) / 50.0f - 1.0f, crash, end && !crash);
    o.demonstration = !end && g() % 3 == 0;
    const float h[kState] = {static_cast<float>(step[a]), 0.5f, -1.0f * a};
    const float cell[kState] = {-2.0f * step[a], 0.25f * ep[a], 3.0f};  // apart from h
    o.h = h, o.c = cell;
    buffer.add(o);
    if (end) ++ep[a], step[a] = 0;
    else ++step[a];
  };
  for (int k = 0; k < 70; ++k) add(r, rng);  // past the capacity: the ring has wrapped
  std::mt19937_64 prio(3);
  for (int k = 0; k < 5; ++k) {
    const SequenceBatch b = r.sample(4, 0.5, prio);
    std::vector<double> td;
    for (int i = 0; i < b.n; ++i) td.push_back(static_cast<double>(prio() % 1000) / 100.0);
    r.updatePriorities(b.starts, td);
  }
  ReplayBuffer loaded(c, 12, kState);
  loaded.deserialize(r.serialize());
  auto same = [](const ReplayBuffer& x, const ReplayBuffer& y, uint64_t seed) {
    std::mt19937_64 gx(seed), gy(seed);
    for (int draw = 0; draw < 20; ++draw) {
      const SequenceBatch a = x.sample(4, 0.6, gx), b = y.sample(4, 0.6, gy);
      EXPECT_EQ(a.frames, b.frames);
      EXPECT_EQ(a.slots, b.slots);
      EXPECT_EQ(a.reset, b.reset);
      EXPECT_EQ(a.h0, b.h0);
      EXPECT_EQ(a.c0, b.c0);
      EXPECT_EQ(a.actions, b.actions);
      EXPECT_EQ(a.rewards, b.rewards);
      EXPECT_EQ(a.terminals, b.terminals);
      EXPECT_EQ(a.mask, b.mask);
      EXPECT_EQ(a.demonstrations, b.demonstrations);
      EXPECT_EQ(a.weights, b.weights);
      EXPECT_EQ(a.starts, b.starts);
      EXPECT_EQ(a.probabilities, b.probabilities);
      EXPECT_NE(a.h0, a.c0) << "the test's states keep h and c apart";
    }
  };
  same(r, loaded, 11);
  // The same new frames into both: the same slots are overwritten and linked.
  const uint32_t ep0[2] = {ep[0], ep[1]}, step0[2] = {step[0], step[1]};
  std::mt19937_64 more(9);
  for (int k = 0; k < 10; ++k) add(r, more);
  ep[0] = ep0[0], ep[1] = ep0[1], step[0] = step0[0], step[1] = step0[1];
  more.seed(9);
  for (int k = 0; k < 10; ++k) add(loaded, more);
  same(r, loaded, 12);
  EXPECT_EQ(loaded.size(), r.size());
  EXPECT_EQ(loaded.transitions(), r.transitions());
}

// A demonstration's mark goes with its transition through sampling and a checkpoint; replay data
// saved before the mark existed loads with no transition marked.
TEST(Replay, DemonstrationsAreMarkedPerTransitionAndKeptInCheckpoints) {
  ReplayConfig c;
  c.capacity = 64, c.sequence_length = 3, c.burn_in = 1, c.prioritized = false, c.stored_state = false;
  ReplayBuffer r(c, 12, 0);
  Source s;
  // Episodes of 6 steps; in odd episodes the odd steps are demonstrations (a mark of its own per
  // transition, so that a sequence's marks differ from step to step).
  for (uint32_t e = 1; e <= 8; ++e)
    for (uint32_t t = 0; t < 6; ++t) {
      ObservationRecord o = s.record(0, e, t, t == 5 ? -1 : 1, 0.1f, false, t == 5);
      o.demonstration = e % 2 == 1 && t % 2 == 1 && t < 5;
      r.add(o);
    }
  auto check = [](const ReplayBuffer& buffer, bool marks) {
    std::mt19937_64 rng(2);
    int marked = 0, unmarked = 0;
    for (int draw = 0; draw < 50; ++draw) {
      const SequenceBatch b = buffer.sample(8, 1.0, rng);
      for (int i = 0; i < b.n; ++i)
        for (int k = 0; k < b.length; ++k) {
          const size_t idx = static_cast<size_t>(k) * b.n + i;
          const uint8_t* frame = &b.frames[(static_cast<size_t>(b.burn_in + k) * b.n + i) * 12];
          const int episode = frame[1], step = frame[2];
          if (b.mask[idx] == 0) {
            EXPECT_EQ(b.demonstrations[idx], 0.0f);
            continue;
          }
          EXPECT_EQ(b.demonstrations[idx], marks && episode % 2 == 1 && step % 2 == 1 ? 1.0f : 0.0f)
              << "episode " << episode << " step " << step;
          (b.demonstrations[idx] > 0 ? marked : unmarked)++;
        }
    }
    EXPECT_GT(unmarked, 0);
    if (marks) EXPECT_GT(marked, 0);
  };
  check(r, true);
  const std::string data = r.serialize();
  ReplayBuffer loaded(c, 12, 0);
  loaded.deserialize(data);
  check(loaded, true);
  // The same data without its last section (the marks: a count and one byte per slot).
  ReplayBuffer old(c, 12, 0);
  old.deserialize(data.substr(0, data.size() - sizeof(uint64_t) - 64));
  check(old, false);
}

TEST(Progress, FiguresWithoutAValueArePrintedAsADashNeverNan) {
  // The random phase: steps at a few hundred per second, no episode ended yet, no update.
  Progress p;
  p.iterations = 1000, p.max_iterations = 150000, p.greedy_probability = 0, p.steps_per_s = 300;
  std::string line = progressLine(p);
  EXPECT_EQ(line.find("nan"), std::string::npos) << line;
  EXPECT_NE(line.find("return last - mean0 -"), std::string::npos) << line;
  EXPECT_NE(line.find("distance mean - |"), std::string::npos) << line;
  EXPECT_NE(line.find("loss - |"), std::string::npos) << line;
  EXPECT_NE(line.find("target features reused - |"), std::string::npos) << line;
  // 149,000 iterations at the random phase's 300 steps/s would read 00:08:16: not a training's ETA.
  EXPECT_EQ(line.substr(line.size() - 6), " ETA -") << line;

  // Training: 40 updates with a loss sum of 2 in the window, 20 steps/s, 9 of 10 target frames reused.
  p.recent = 4, p.episodes = 7, p.last_return = 1.5, p.mean_return = 0.25, p.mean_distance_m = 3.04;
  p.greedy_probability = 0.5, p.updates_in_window = 40, p.loss_sum = 2, p.steps_per_s = 20, p.updates_per_s = 10;
  p.target_frames = 10, p.target_frames_computed = 1;
  line = progressLine(p);
  EXPECT_EQ(line,
            "it 1000/150000 | episodes 7 | return last 1.50 mean4 0.25 | distance mean 3.0 m | greedy p 0.50 | "
            "loss 0.0500 | 20.0 steps/s | 10.00 updates/s | target features reused 90 % | ETA 02:04:10");
  // With demonstrations: their share of the batches and the margin loss, means over the window.
  p.demonstrations = true, p.demonstration_share_sum = 10, p.margin_loss_sum = 4;
  EXPECT_NE(progressLine(p).find("target features reused 90 % | demonstrations 25 % of the batch, margin loss 0.1000 | ETA"),
            std::string::npos)
      << progressLine(p);
  p.demonstrations = false;
  p.max_iterations = 0;  // no limit: no ETA
  EXPECT_EQ(progressLine(p).substr(progressLine(p).size() - 6), " ETA -");
  EXPECT_EQ(hms(-1), "--:--:--");
  EXPECT_EQ(hms(3661.5), "01:01:01");
}

// The burn-in starts from the LSTM state stored with its first frame (R2D2's stored state), not
// with the sequence's first frame: episodes of 12 steps, sequences of 3 after 2 burn-in frames.
// Each frame's stored h says where it comes from (agent, episode, step) and its c says so again in
// another form, so a state from the wrong frame, or h where c belongs, is seen.
TEST(Replay, BurnInStartsFromTheStateStoredAtItsFirstFrame) {
  ReplayConfig c;
  c.capacity = 256, c.sequence_length = 3, c.burn_in = 2, c.prioritized = false, c.stored_state = true;
  ReplayBuffer r(c, 12, 3);
  Source s;
  auto h_of = [](int a, uint32_t e, uint32_t t) { return std::vector<float>{float(a), float(e), float(t)}; };
  auto c_of = [](int a, uint32_t e, uint32_t t) { return std::vector<float>{-float(t), 100.0f + float(e), 10.0f * float(a)}; };
  for (uint32_t e = 1; e <= 8; ++e)
    for (uint32_t t = 0; t <= 12; ++t)
      for (int a = 0; a < 2; ++a) {
        ObservationRecord o = s.record(a, e, t, t < 12 ? 1 : -1, t == 0 ? 0.f : 0.5f, false, t == 12);
        const std::vector<float> h = h_of(a, e, t), cc = c_of(a, e, t);
        o.h = h.data(), o.c = cc.data();
        r.add(o);
      }
  std::mt19937_64 rng(8);
  int with_full_burn_in = 0;
  for (int draw = 0; draw < 100; ++draw) {
    const SequenceBatch b = r.sample(8, 1.0, rng);
    ASSERT_EQ(b.state_size, 3);
    for (int i = 0; i < b.n; ++i) {
      int first = 0;  // the frame where the state starts: a padded burn-in repeats it
      while (first < b.burn_in && !b.reset[static_cast<size_t>(first) * b.n + i]) ++first;
      const uint8_t* f = &b.frames[(static_cast<size_t>(first) * b.n + i) * 12];
      const uint8_t* start = &b.frames[(static_cast<size_t>(b.burn_in) * b.n + i) * 12];
      const std::vector<float> h0(b.h0.begin() + i * 3, b.h0.begin() + (i + 1) * 3);
      const std::vector<float> c0(b.c0.begin() + i * 3, b.c0.begin() + (i + 1) * 3);
      EXPECT_EQ(h0, h_of(f[0], f[1], f[2])) << "h0 is not the state stored at the burn-in's first frame";
      EXPECT_EQ(c0, c_of(f[0], f[1], f[2])) << "c0 is not the state stored at the burn-in's first frame";
      if (first == 0 && start[2] == f[2] + b.burn_in) ++with_full_burn_in;
    }
  }
  EXPECT_GT(with_full_burn_in, 400) << "most samples should have a whole burn-in in episodes of 12 steps";
}

// The maximum tree: a write on either side of the root raises the maximum, and lowering the
// largest leaf lowers it again (recomputed from both children, never kept stale).
TEST(SumTree, MaximumFollowsWritesOnEitherSide) {
  SumTree t(16);  // leaves 0-7 under the root's left child, 8-15 under its right
  t.set(2, 3.0);
  EXPECT_DOUBLE_EQ(t.max(), 3.0);
  t.set(13, 7.0);  // right side
  EXPECT_DOUBLE_EQ(t.max(), 7.0);
  t.set(5, 9.0);  // left side
  EXPECT_DOUBLE_EQ(t.max(), 9.0);
  t.set(5, 1.0);
  EXPECT_DOUBLE_EQ(t.max(), 7.0) << "the right side's maximum, once the left one is lowered";
  t.set(13, 0.0);
  EXPECT_DOUBLE_EQ(t.max(), 3.0);
  t.set(15, 4.0);  // the last leaf
  EXPECT_DOUBLE_EQ(t.max(), 4.0);
}

// Prioritised replay (Eqs. 7-8) beyond the proportions: IS weights at most 1 with the batch's
// largest exactly 1; a new transition enters at the largest priority so far (it is seen before
// its TD error is known); a zero TD error keeps the floor's priority (still sampled); alpha = 0
// samples uniformly.
TEST(Replay, NewTransitionsEnterAtTheLargestPriorityAndWeightsPeakAtOne) {
  ReplayConfig c;
  c.capacity = 64, c.alpha = 0.6, c.prioritized = true, c.priority_floor = 0.05;  // large enough that the floor transition is drawn (about 10 of 2400)
  ReplayBuffer r(c, 12, 0);
  Source s;
  const int K = 8;
  for (int e = 0; e < K; ++e) {
    r.add(s.record(0, e, 0, 1, 0.f, false));
    r.add(s.record(0, e, 1, -1, 1.f, true));
  }
  std::vector<size_t> starts;
  std::vector<double> td;
  for (int e = 0; e < K; ++e) starts.push_back(2 * e), td.push_back(e == 3 ? 50.0 : (e == 5 ? 0.0 : 1.0 + e));
  r.updatePriorities(starts, td);
  std::mt19937_64 rng(5);
  const double total_before = [&] {
    double sum = 0;
    for (int e = 0; e < K; ++e) sum += std::pow(std::abs(td[e]) + 0.05, 0.6);
    return sum;
  }();
  // A new episode's transition: its priority is that of |TD| = 50, the largest so far.
  r.add(s.record(0, 100, 0, 2, 0.f, false));
  r.add(s.record(0, 100, 1, -1, 1.f, true));
  const double largest = std::pow(50.0 + 0.05, 0.6);
  bool saw_new = false, saw_floor = false;
  for (int k = 0; k < 400; ++k) {
    const SequenceBatch b = r.sample(6, 0.4, rng);
    float wmax = 0;
    for (int i = 0; i < 6; ++i) {
      EXPECT_LE(b.weights[i], 1.0f);
      EXPECT_GT(b.weights[i], 0.0f);
      wmax = std::max(wmax, b.weights[i]);
      if (b.starts[i] == 2 * K) {
        saw_new = true;
        EXPECT_NEAR(b.probabilities[i], largest / (total_before + largest), 1e-9) << "a new transition's priority";
      }
      if (b.starts[i] == 10) {
        saw_floor = true;
        EXPECT_NEAR(b.probabilities[i], std::pow(0.05, 0.6) / (total_before + largest), 1e-12) << "the floor";
      }
    }
    EXPECT_FLOAT_EQ(wmax, 1.0f) << "weights divided by the batch's largest";
  }
  EXPECT_TRUE(saw_new);
  EXPECT_TRUE(saw_floor) << "a zero TD error keeps the floor's priority";
  // alpha = 0: every priority p^0 = 1, uniform sampling and weights of 1.
  ReplayConfig flat = c;
  flat.alpha = 0.0;
  ReplayBuffer u(flat, 12, 0);
  for (int e = 0; e < K; ++e) {
    u.add(s.record(0, e, 0, 1, 0.f, false));
    u.add(s.record(0, e, 1, -1, 1.f, true));
  }
  u.updatePriorities(starts, td);
  const SequenceBatch b = u.sample(K, 1.0, rng);
  for (int i = 0; i < K; ++i) {
    EXPECT_NEAR(b.probabilities[i], 1.0 / K, 1e-12);
    EXPECT_FLOAT_EQ(b.weights[i], 1.0f);
  }
}
