// The depth reward (Eqs. 9-13) against hand-computed windows.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "reward/reward.h"

using namespace uav_dqn::reward;

TEST(Reward, CentralWindowTrimmedMean) {
  RewardConfig c;
  c.thresh_m = 10.0;
  c.window_width_fraction = 0.5;  // 2 x 2 of 4 x 4
  c.window_height_fraction = 0.5;
  c.trim_fraction = 0.25;  // 4 values: drop one at each end
  c.crash_threshold = 0.07;
  const DepthReward r(c);
  // 4x4 image; the central 2x2 window holds 1, 2, 8, 30 (30 is clipped at 10). Outer pixels are
  // zeros and must not count.
  const std::vector<float> img{0, 0, 0, 0,  //
                               0, 1, 2, 0,  //
                               0, 8, 30, 0,  //
                               0, 0, 0, 0};
  const RewardResult res = r.compute(img.data(), 4, 4, 4);
  // Normalised: 0.1, 0.2, 0.8, 1.0; drop 0.1 and 1.0; mean of 0.2 and 0.8 = 0.5.
  EXPECT_NEAR(res.depth_score, 0.5, 1e-7);
  EXPECT_NEAR(res.reward, 0.5, 1e-7);
  EXPECT_FALSE(res.crash);
}

TEST(Reward, NanCountsAsThreshAndStrideIsHonoured) {
  RewardConfig c;
  c.thresh_m = 5.0;
  c.window_width_fraction = 1.0;  // all of 3 x 1
  c.window_height_fraction = 1.0;
  c.trim_fraction = 0.0;
  const DepthReward r(c);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Width 3, stride 5 (padding after each row), 1 row.
  const std::vector<float> img{nan, 2.5, std::numeric_limits<float>::infinity(), -7, -7};
  const RewardResult res = r.compute(img.data(), 3, 1, 5);
  EXPECT_NEAR(res.depth_score, (1.0 + 0.5 + 1.0) / 3, 1e-7);
}

TEST(Reward, CrashBelowThreshold) {
  RewardConfig c;
  c.thresh_m = 20.0;
  c.window_width_fraction = c.window_height_fraction = 1.0;
  c.trim_fraction = 0.1;  // floor(0.9) = 0 dropped
  c.crash_threshold = 0.07;
  const DepthReward r(c);
  std::vector<float> img(9, 1.3f);  // 1.3 / 20 = 0.065 < 0.07
  RewardResult res = r.compute(img.data(), 3, 3, 3);
  EXPECT_TRUE(res.crash);
  EXPECT_DOUBLE_EQ(res.reward, -1.0);
  EXPECT_NEAR(res.depth_score, 0.065, 1e-7);
  img.assign(9, 1.5f);  // 0.075
  res = r.compute(img.data(), 3, 3, 3);
  EXPECT_FALSE(res.crash);
  EXPECT_NEAR(res.reward, 0.075, 1e-7);
}

TEST(Reward, TrimmingDropsOutliersAtBothEnds) {
  RewardConfig c;
  c.thresh_m = 100.0;
  c.window_width_fraction = 1.0;
  c.window_height_fraction = 1.0;
  c.trim_fraction = 0.2;  // drop 2 at each end of 10
  const DepthReward r(c);
  const std::vector<float> img{50, 0, 100, 40, 60, 1, 99, 45, 55, 50};
  // Sorted: 0 1 | 40 45 50 50 55 60 | 99 100 -> mean 50 -> 0.5
  EXPECT_NEAR(r.compute(img.data(), 10, 1, 10).depth_score, 0.5, 1e-7);
}

TEST(Reward, BadConfigAndSmallImages) {
  RewardConfig c;
  c.trim_fraction = 0.5;
  EXPECT_THROW(DepthReward{c}, std::invalid_argument);
  c = RewardConfig{};
  c.thresh_m = std::nan("");
  EXPECT_THROW(DepthReward{c}, std::invalid_argument);
  c = RewardConfig{};
  c.window_width_fraction = 0.0;
  EXPECT_THROW(DepthReward{c}, std::invalid_argument);
  c.window_width_fraction = 1.5;
  EXPECT_THROW(DepthReward{c}, std::invalid_argument);
  c = RewardConfig{};
  const DepthReward r(c);
  const std::vector<float> img(40 * 40, 1.0f);
  EXPECT_THROW(r.compute(img.data(), 0, 40, 40), std::invalid_argument);
  EXPECT_THROW(r.compute(img.data(), 40, 40, 20), std::invalid_argument);
}

// The window is the same part of the view for every camera: PEDRA's 160x90 of 320x180, the central
// half of the small camera too.
TEST(Reward, WindowIsAFractionOfTheImage) {
  const DepthReward r(RewardConfig{});
  EXPECT_EQ(r.windowSize(320, 180), std::make_pair(160, 90));
  EXPECT_EQ(r.windowSize(103, 103), std::make_pair(52, 52));
  EXPECT_EQ(r.windowSize(1, 1), std::make_pair(1, 1));
  // Only the central 160x90 of a 320x180 image counts: 1 m there, 0.1 m (a crash) around it.
  std::vector<float> img(320 * 180, 0.1f);
  for (int y = 45; y < 135; ++y)
    for (int x = 80; x < 240; ++x) img[y * 320 + x] = 1.0f;
  EXPECT_NEAR(r.compute(img.data(), 320, 180, 320).depth_score, 1.0 / 20.0, 1e-6);
}
