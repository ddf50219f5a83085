// The validation tables' arithmetic (spreadOf, summarizeFlights) against exact values, and offline
// replay's TD errors and summary against a hand calculation from the policy's own Q-values: no
// bootstrap after a terminal, bootstrap through a truncation, a recurrent policy's state carried
// through the episode and reset at the next.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include <unistd.h>

#include "evaluation/metrics.h"
#include "evaluation/policy_replay.h"
#include "learner/dqn.h"

namespace fs = std::filesystem;
using namespace uav_dqn;
using evaluation::EpisodeRecord;

namespace {

const std::string kTiny = std::string(UAV_DQN_SOURCE_DIR) + "/test/config/tiny.yaml";

EpisodeRecord flight(double distance, double time_per_metre, int end_reason) {
  EpisodeRecord e;
  e.distance_m = distance;
  e.time_per_metre_s = time_per_metre;
  e.end_reason = end_reason;
  return e;
}

}  // namespace

TEST(Metrics, SpreadIsMeanSampleSdMinMax) {
  const evaluation::Spread s = evaluation::spreadOf({1, 2, 3, 4, std::nan(""), INFINITY});
  EXPECT_EQ(s.n, 4u);  // non-finite values left out
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.stddev, std::sqrt(5.0 / 3.0), 1e-12);  // sample sd: sum of squares 5, n - 1 = 3
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 4);
  const evaluation::Spread one = evaluation::spreadOf({7});
  EXPECT_EQ(one.n, 1u);
  EXPECT_DOUBLE_EQ(one.mean, 7);
  EXPECT_TRUE(std::isnan(one.stddev));
  const evaluation::Spread none = evaluation::spreadOf({});
  EXPECT_EQ(none.n, 0u);
  EXPECT_TRUE(std::isnan(none.mean) && std::isnan(none.min) && std::isnan(none.max));
}

TEST(Metrics, FlightSummaryCountsEndsAndSpreads) {
  // Distances 10, 20, 0 (crashed at once) and 30; end reasons crash, collision, crash, cap.
  const std::vector<EpisodeRecord> f{flight(10, 0.02, 0), flight(20, 0.04, 1), flight(0, 0.0, 0), flight(30, 0.03, 3)};
  const evaluation::FlightSummary s = evaluation::summarizeFlights(f);
  EXPECT_EQ(s.flights, 4u);
  EXPECT_DOUBLE_EQ(s.distance_m.mean, 15.0);
  EXPECT_NEAR(s.distance_m.stddev, std::sqrt(500.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.distance_m.min, 0);
  EXPECT_DOUBLE_EQ(s.distance_m.max, 30);
  // Time per metre only over the flights that flew some distance.
  EXPECT_EQ(s.time_per_metre_s.n, 3u);
  EXPECT_NEAR(s.time_per_metre_s.mean, 0.03, 1e-12);
  EXPECT_EQ(s.crashes, 2u);
  EXPECT_EQ(s.collisions, 1u);
  EXPECT_EQ(s.timeouts, 0u);
  EXPECT_EQ(s.capped, 1u);
}

class Replay : public ::testing::TestWithParam<bool> {};  // recurrent or feed-forward

TEST_P(Replay, TdErrorsByHand) {
  learner::LearnerConfig config = learner::loadLearnerConfig(kTiny);
  config.network.recurrent = GetParam();
  if (!config.network.recurrent) config.replay.sequence_length = 1, config.replay.burn_in = 0;
  const fs::path checkpoint = fs::temp_directory_path() / ("uav_dqn_metrics_" + std::to_string(getpid()) + ".pt");
  learner::DqnLearner(config).saveCheckpoint(checkpoint.string(), false);
  evaluation::PolicyReplay replay(config, checkpoint.string());
  learner::Policy policy(config.network, 0);
  policy.loadCheckpointWeights(checkpoint.string());

  const int n = config.network.input_size;
  std::vector<std::vector<uint8_t>> frames;
  for (int i = 0; i < 5; ++i) {
    std::vector<uint8_t> px(static_cast<size_t>(n) * n * 3);
    for (size_t k = 0; k < px.size(); ++k) px[k] = static_cast<uint8_t>((k * (7 + i) + 31 * i) % 251);
    frames.push_back(px);
  }
  // Episode 1: steps 0..2, a crash (terminal) at step 2. Episode 2: steps 0..1, the bag ends in the
  // middle (the last step waits for a next observation that does not come: no TD error).
  struct In {
    uint32_t episode, step;
    int frame, action;
    float reward;
    bool terminal;
  };
  const std::vector<In> in{{1, 0, 0, 3, 0.0f, false}, {1, 1, 1, 7, 0.5f, false}, {1, 2, 2, -1, -1.0f, true},
                           {2, 0, 3, 12, 0.0f, false}, {2, 1, 4, 12, 0.8f, false}};
  std::vector<evaluation::ReplayedStep> out;
  for (const In& s : in) {
    evaluation::RecordedStep r;
    r.agent = "uav0", r.episode = s.episode, r.step = s.step, r.pixels = frames[s.frame].data();
    r.recorded_action = s.action, r.reward = s.reward, r.terminal = s.terminal;
    for (auto& done : replay.add(r)) out.push_back(done);
  }
  for (auto& done : replay.finish()) out.push_back(done);
  ASSERT_EQ(out.size(), 5u);

  // The Q-values the policy itself gives, its state carried through an episode, zero at a start.
  std::vector<std::vector<float>> q;
  learner::RecurrentState state;
  for (const In& s : in) {
    if (s.step == 0) state = learner::RecurrentState{};
    q.push_back(policy.act(frames[s.frame].data(), state, 1.0, false).q);
  }
  const double gamma = config.update.gamma;
  auto maxq = [](const std::vector<float>& v) { return *std::max_element(v.begin(), v.end()); };
  for (size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(out[i].q.size(), q[i].size());
    for (size_t a = 0; a < q[i].size(); ++a) EXPECT_NEAR(out[i].q[a], q[i][a], 1e-5) << "step " << i;
    EXPECT_EQ(out[i].action, std::max_element(q[i].begin(), q[i].end()) - q[i].begin());
  }
  EXPECT_NEAR(out[0].td_error, 0.5 + gamma * maxq(q[1]) - q[0][3], 1e-4);  // bootstraps from step 1
  EXPECT_NEAR(out[1].td_error, -1.0 - q[1][7], 1e-4);                       // the crash: no bootstrap
  EXPECT_TRUE(std::isnan(out[2].td_error));                                 // the last observation
  EXPECT_NEAR(out[3].td_error, 0.8 + gamma * maxq(q[4]) - q[3][12], 1e-4);  // a new episode, its own state
  EXPECT_TRUE(std::isnan(out[4].td_error));                                 // the bag ended

  const evaluation::ReplaySummary sum = evaluation::summarizeReplay(out);
  EXPECT_EQ(sum.steps, 5u);
  EXPECT_EQ(sum.with_action, 4u);
  EXPECT_EQ(sum.with_td, 3u);
  size_t agree = 0;
  for (size_t i : {0, 1, 3, 4}) agree += out[i].action == in[i].action;
  EXPECT_EQ(sum.agreements, agree);
  const double mean_abs = (std::abs(out[0].td_error) + std::abs(out[1].td_error) + std::abs(out[3].td_error)) / 3;
  EXPECT_NEAR(sum.mean_abs_td, mean_abs, 1e-5);
  fs::remove(checkpoint);
}

INSTANTIATE_TEST_SUITE_P(Networks, Replay, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "recurrent" : "feed_forward"; });
