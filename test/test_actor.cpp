// The actor's cores: the reactive reference policy steers towards the deepest cell of the image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "actor/episode.h"
#include "actor/reference_policy.h"
#include "deploy/setpoint.h"

using uav_dqn::actor::gapAction;
using uav_dqn::actor::GapConfig;
using uav_dqn::actor::reactiveAction;

namespace {

const std::vector<double> kClimb{-12, -6, 0, 6, 12}, kYaw{-21.3, -10.7, 0, 10.7, 21.3};

// A 50x50 depth image at 2 m everywhere but the block of cell (row, col) at `far` metres.
std::vector<float> imageWithDeepCell(int row, int col, float far) {
  std::vector<float> d(50 * 50, 2.0f);
  for (int v = row * 10; v < row * 10 + 10; ++v)
    for (int u = col * 10; u < col * 10 + 10; ++u) d[v * 50 + u] = far;
  return d;
}

}  // namespace

TEST(Reactive, SteersTowardsTheDeepestCell) {
  // Top-left cell: the largest climb (index 4) and the largest yaw, to the left (index 4).
  auto d = imageWithDeepCell(0, 0, 9.0f);
  EXPECT_EQ(reactiveAction(d.data(), 50, 50, 50 * 4, kClimb, kYaw, 20.0f), 4 * 5 + 4);
  // Bottom-right: dive (climb index 0), turn right (yaw index 0).
  d = imageWithDeepCell(4, 4, 9.0f);
  EXPECT_EQ(reactiveAction(d.data(), 50, 50, 50 * 4, kClimb, kYaw, 20.0f), 0);
  // No return (NaN/inf) counts as the farthest depth.
  d = imageWithDeepCell(2, 1, std::numeric_limits<float>::infinity());
  EXPECT_EQ(reactiveAction(d.data(), 50, 50, 50 * 4, kClimb, kYaw, 20.0f), 2 * 5 + 3);
  // A flat wall: no cell is deeper; fly straight on.
  std::vector<float> flat(50 * 50, 3.0f);
  EXPECT_EQ(reactiveAction(flat.data(), 50, 50, 50 * 4, kClimb, kYaw, 20.0f), 2 * 5 + 2);
  // The grid order follows the angles, not their order in the lists.
  d = imageWithDeepCell(0, 0, 9.0f);
  EXPECT_EQ(reactiveAction(d.data(), 50, 50, 50 * 4, {12, 0, -12}, {21.3, 0, -21.3}, 20.0f), 0);
  EXPECT_THROW(reactiveAction(d.data(), 3, 3, 12, kClimb, kYaw, 20.0f), std::invalid_argument);
}

// The gap rule on a 100x60 depth image: columns (u) and rows (v) set to depths by hand.
struct DepthImage {
  std::vector<float> d = std::vector<float>(100 * 60, 10.0f);
  void columns(int u0, int u1, float depth) {
    for (int v = 0; v < 60; ++v)
      for (int u = u0; u <= u1; ++u) d[v * 100 + u] = depth;
  }
  void rows(int v0, int v1, float depth) {
    for (int v = v0; v <= v1; ++v)
      for (int u = 0; u < 100; ++u) d[v * 100 + u] = depth;
  }
  int gap(const GapConfig& c = GapConfig{}) const { return gapAction(d.data(), 100, 60, 100 * 4, kClimb, kYaw, c); }
};

TEST(Gap, SteersToTheWidestGapThatTheBodyFitsThrough) {
  DepthImage straight;  // walls at 1 m on both sides, open in the middle: straight on
  straight.columns(0, 29, 1.0f), straight.columns(70, 99, 1.0f);
  EXPECT_EQ(straight.gap(), 2 * 5 + 2);
  DepthImage right;  // open on the right only: the largest right turn
  right.columns(0, 69, 1.0f);
  EXPECT_EQ(right.gap(), 2 * 5 + 0);
  // A narrow slot far left and a wide gap slightly right, both 10 m deep: the wide one (centre at
  // -11.8 deg: yaw -10.7), not the first found or the farthest.
  DepthImage two;
  two.columns(0, 99, 1.0f), two.columns(5, 14, 10.0f), two.columns(50, 74, 10.0f);
  EXPECT_EQ(two.gap(), 2 * 5 + 1);
  // A slot of 2.8 deg on the right is narrower than the body with its margin (5.2 deg at 10 m):
  // no gap, so the largest turn towards the side with more room in all (the left: 1.9 m).
  DepthImage slot;
  slot.columns(0, 49, 1.9f), slot.columns(50, 99, 0.8f), slot.columns(85, 89, 10.0f);
  EXPECT_EQ(slot.gap(), 2 * 5 + 4);
  GapConfig thin;  // without the margin the slot would do
  thin.body_radius_m = 0.01, thin.margin_m = 0.0;
  EXPECT_EQ(slot.gap(thin), 2 * 5 + 0);
  EXPECT_THROW(gapAction(straight.d.data(), 3, 3, 12, kClimb, kYaw, GapConfig{}), std::invalid_argument);
}

TEST(Gap, ClimbsTowardsFreeRowsAndSlowsUnderTheCeiling) {
  GapConfig wide;  // a 150 deg camera: four rows are 17 deg
  wide.hfov_rad = 150.0 * M_PI / 180.0;
  DepthImage open;  // something low ahead (rows 44-59): climb at the largest angle
  open.rows(44, 59, 0.3f);
  EXPECT_EQ(open.gap(wide), 4 * 5 + 2);
  DepthImage ceiling = open;  // ... under a ceiling 1 m ahead-above: the gentlest climb
  ceiling.rows(0, 7, 1.0f);
  EXPECT_EQ(ceiling.gap(wide), 3 * 5 + 2);
  ceiling.rows(0, 7, 0.5f);  // ... 0.5 m: no climb at all
  EXPECT_EQ(ceiling.gap(wide), 2 * 5 + 2);
  DepthImage low;  // the ceiling close and the floor far: descend
  low.rows(0, 7, 1.0f);
  EXPECT_EQ(low.gap(), 1 * 5 + 2);
}

// The camera image reaches the network as training expects: the paper's 320x180 frame squeezed to
// 103x103 (the whole frame, both axes scaled on their own: the aspect is not kept), each output
// pixel the area-weighted mean of the source pixels it covers (OpenCV's INTER_AREA, as
// resizeRgb documents). The reference is computed here from that definition. The content has a
// gradient along each axis and a fine checker, so a flip, a crop, a kept aspect or another
// interpolation each lands far outside the tolerance.
TEST(Preprocess, TheCameraFrameIsSqueezedToTheInputByAreaAveraging) {
  const int W = 320, H = 180, S = 103;
  std::vector<uint8_t> frame(static_cast<size_t>(W) * H * 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      uint8_t* p = &frame[(static_cast<size_t>(y) * W + x) * 3];
      p[0] = static_cast<uint8_t>(x * 255 / (W - 1));
      p[1] = static_cast<uint8_t>(y * 255 / (H - 1));
      p[2] = ((x / 3 + y / 3) % 2) ? 230 : 20;
    }
  std::vector<uint8_t> out;
  uav_dqn::actor::resizeRgb(frame.data(), frame.size(), W, H, W * 3, S, out);
  ASSERT_EQ(out.size(), static_cast<size_t>(S) * S * 3);
  const double sx = double(W) / S, sy = double(H) / S;
  double worst = 0, sum = 0;
  for (int v = 0; v < S; ++v)
    for (int u = 0; u < S; ++u)
      for (int ch = 0; ch < 3; ++ch) {
        double acc = 0, area = 0;
        for (int y = static_cast<int>(v * sy); y < std::min(H, static_cast<int>(std::ceil((v + 1) * sy))); ++y)
          for (int x = static_cast<int>(u * sx); x < std::min(W, static_cast<int>(std::ceil((u + 1) * sx))); ++x) {
            const double wx = std::min<double>(x + 1, (u + 1) * sx) - std::max<double>(x, u * sx);
            const double wy = std::min<double>(y + 1, (v + 1) * sy) - std::max<double>(y, v * sy);
            if (wx <= 0 || wy <= 0) continue;
            acc += wx * wy * frame[(static_cast<size_t>(y) * W + x) * 3 + ch];
            area += wx * wy;
          }
        const double err = std::abs(acc / area - out[(static_cast<size_t>(v) * S + u) * 3 + ch]);
        worst = std::max(worst, err), sum += err;
      }
  const double mean = sum / (S * S * 3);
  std::printf("resize 320x180 -> 103x103 against area averaging: max |error| %.2f, mean %.3f\n", worst, mean);
  EXPECT_LE(worst, 2.0);   // OpenCV rounds and uses fixed-point weights
  EXPECT_LE(mean, 0.6);
}

// policy_node's two conversions. Camera images of every encoding it takes reach the network as
// the same rgb8 input the actor gives it (one resize); another encoding is refused by name.
TEST(Deploy, EveryEncodingGivesTheActorsInput) {
  const int w = 32, h = 18;
  std::vector<uint8_t> rgb(w * h * 3), bgr(w * h * 3), rgba(w * h * 4), bgra(w * h * 4), mono(w * h), grey_rgb(w * h * 3);
  for (int i = 0; i < w * h; ++i) {
    const uint8_t r = static_cast<uint8_t>(i * 7), g = static_cast<uint8_t>(i * 13 + 5), b = static_cast<uint8_t>(255 - i);
    rgb[3 * i] = r, rgb[3 * i + 1] = g, rgb[3 * i + 2] = b;
    bgr[3 * i] = b, bgr[3 * i + 1] = g, bgr[3 * i + 2] = r;
    rgba[4 * i] = r, rgba[4 * i + 1] = g, rgba[4 * i + 2] = b, rgba[4 * i + 3] = 77;
    bgra[4 * i] = b, bgra[4 * i + 1] = g, bgra[4 * i + 2] = r, bgra[4 * i + 3] = 77;
    mono[i] = g, grey_rgb[3 * i] = grey_rgb[3 * i + 1] = grey_rgb[3 * i + 2] = g;
  }
  std::vector<uint8_t> expected, grey, out;
  uav_dqn::actor::resizeRgb(rgb.data(), rgb.size(), w, h, w * 3, 10, expected);
  uav_dqn::actor::resizeRgb(grey_rgb.data(), grey_rgb.size(), w, h, w * 3, 10, grey);
  using uav_dqn::actor::toNetworkInput;
  toNetworkInput("rgb8", rgb.data(), rgb.size(), w, h, w * 3, 10, out);
  EXPECT_EQ(out, expected);
  toNetworkInput("bgr8", bgr.data(), bgr.size(), w, h, w * 3, 10, out);
  EXPECT_EQ(out, expected);
  toNetworkInput("rgba8", rgba.data(), rgba.size(), w, h, w * 4, 10, out);
  EXPECT_EQ(out, expected);
  toNetworkInput("bgra8", bgra.data(), bgra.size(), w, h, w * 4, 10, out);
  EXPECT_EQ(out, expected);
  toNetworkInput("mono8", mono.data(), mono.size(), w, h, w, 10, out);
  EXPECT_EQ(out, grey);
  try {
    toNetworkInput("16UC1", mono.data(), mono.size(), w, h, w * 2, 10, out);
    ADD_FAILURE() << "16UC1 taken as a camera image";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("encoding '16UC1'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(toNetworkInput("bgr8", bgr.data(), bgr.size() - 1, w, h, w * 3, 10, out), std::invalid_argument);
}

// The depth a network sees (network.input depth, rgbd): min(d, max) / max in 8 bits, as the reward
// reads the depth (NaN and beyond the range: max; below zero: 0), area-averaged to the input size;
// rgbd interleaves r, g, b and the depth per pixel. Missing or short images are refused.
TEST(DepthInput, TheRewardsReadingOfTheDepthInEightBits) {
  // 8 x 8 in 2 x 2 blocks of one value each, shrunk to 4 x 4: each output pixel is its block's.
  const float block[4][4] = {{4.0f, 15.0f, NAN, 25.0f}, {-3.0f, 0.0f, 20.0f, 4.0f},
                             {INFINITY, 4.0f, 4.0f, 4.0f}, {15.0f, 15.0f, 15.0f, 15.0f}};
  const uint8_t want[4][4] = {{51, 191, 255, 255}, {0, 0, 255, 51}, {255, 51, 51, 51}, {191, 191, 191, 191}};
  std::vector<float> depth(64);
  for (int v = 0; v < 8; ++v)
    for (int u = 0; u < 8; ++u) depth[v * 8 + u] = block[v / 2][u / 2];
  const uav_dqn::actor::ImageView view{reinterpret_cast<const uint8_t*>(depth.data()), depth.size() * 4, 8, 8, 32};
  std::vector<uint8_t> out;
  uav_dqn::actor::depthToNetwork(view, 4, 20.0, out);
  ASSERT_EQ(out.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(out[i], want[i / 4][i % 4]) << "pixel " << i;

  uav_dqn::learner::NetworkConfig net;
  net.input_size = 4, net.depth_max_m = 20.0;
  std::vector<uint8_t> rgb(8 * 8 * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(10 + i % 3);  // r 10, g 11, b 12
  const uav_dqn::actor::ImageView colour{rgb.data(), rgb.size(), 8, 8, 24};
  net.input = "rgbd";
  uav_dqn::actor::networkInput(net, colour, view, out);
  ASSERT_EQ(out.size(), 64u);
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(out[4 * i], 10);
    EXPECT_EQ(out[4 * i + 1], 11);
    EXPECT_EQ(out[4 * i + 2], 12);
    EXPECT_EQ(out[4 * i + 3], want[i / 4][i % 4]) << "pixel " << i;
  }
  net.input = "depth";
  uav_dqn::actor::networkInput(net, {}, view, out);
  EXPECT_EQ(out.size(), 16u);
  net.input = "rgb";
  uav_dqn::actor::networkInput(net, colour, {}, out);
  EXPECT_EQ(out.size(), 48u);
  // A network that sees depth without a depth image, or a buffer short of its rows: refused.
  net.input = "rgbd";
  EXPECT_THROW(uav_dqn::actor::networkInput(net, colour, {}, out), std::invalid_argument);
  uav_dqn::actor::ImageView shortened = view;
  shortened.bytes -= 4;
  EXPECT_THROW(uav_dqn::actor::depthToNetwork(shortened, 4, 20.0, out), std::invalid_argument);
}

// network.depth_hole_fill_px: a hole in a wall (no data, NaN) reads as the nearest surface around
// it, not as an opening; a region without data wider than the fill (far space) stays far, less
// its border; off (0), a hole is far, as before.
TEST(DepthInput, HolesInAWallAreFilledFromTheNearestSurface) {
  const int W = 16, H = 16;
  std::vector<float> depth(W * H, 2.0f);  // a wall 2 m ahead on the left half
  for (int v = 0; v < H; ++v)
    for (int u = 8; u < W; ++u) depth[v * W + u] = NAN;  // no data on the right half (beyond range)
  depth[3 * W + 4] = depth[3 * W + 5] = depth[4 * W + 4] = depth[4 * W + 5] = NAN;  // a 2 x 2 hole in the wall
  depth[2 * W + 6] = 1.5f;                                                          // a nearer spot beside it
  std::vector<float> filled = depth;
  uav_dqn::actor::fillDepthHoles(filled.data(), W, H, 2);
  EXPECT_FLOAT_EQ(filled[3 * W + 5], 1.5f) << "a hole takes the nearest (smallest) depth around it";
  EXPECT_FLOAT_EQ(filled[4 * W + 4], 2.0f);
  EXPECT_FLOAT_EQ(filled[0 * W + 8], 2.0f) << "the far region's border: the surface beside it";
  EXPECT_FLOAT_EQ(filled[0 * W + 9], 2.0f);
  EXPECT_TRUE(std::isnan(filled[0 * W + 10])) << "beyond fill_px of any surface: still no data";
  EXPECT_TRUE(std::isnan(filled[15 * W + 15]));
  const uav_dqn::actor::ImageView view{reinterpret_cast<const uint8_t*>(depth.data()), depth.size() * 4, W, H, W * 4};
  std::vector<uint8_t> off, on;
  uav_dqn::actor::depthToNetwork(view, W, 20.0, off, 0);
  uav_dqn::actor::depthToNetwork(view, W, 20.0, on, 2);
  EXPECT_EQ(off[3 * W + 4], 255) << "unfilled, a hole reads as far";
  EXPECT_EQ(on[3 * W + 4], 26) << "filled, as the wall: round(2 / 20 * 255)";
  EXPECT_EQ(on[5 * W + 12], 255) << "far space stays far";
  uav_dqn::learner::NetworkConfig net;
  net.input = "depth", net.input_size = W, net.depth_hole_fill_px = 2;
  std::vector<uint8_t> through;
  uav_dqn::actor::networkInput(net, {}, view, through);
  EXPECT_EQ(through, on) << "networkInput applies the configuration's fill";
}

// network.depth_valid_channel: a second channel, the share of camera pixels with data, tells a
// hole (no data) from a far surface, which the depth channel reads alike; the depth channel is the
// one-channel input's, and the share is taken before any filling.
TEST(DepthInput, TheValidChannelTellsNoDataFromAFarSurface) {
  const int W = 8, H = 8;
  std::vector<float> depth(W * H, 25.0f);       // a far surface (beyond depth_max_m) everywhere ...
  for (int u = 0; u < 4; ++u) depth[u] = NAN;   // ... but no data in the first row's left half
  depth[1 * W + 0] = NAN;                       // and below its first pixel
  const uav_dqn::actor::ImageView view{reinterpret_cast<const uint8_t*>(depth.data()), depth.size() * 4, W, H, W * 4};
  std::vector<uint8_t> one, two;
  uav_dqn::actor::depthToNetwork(view, W, 20.0, one);
  uav_dqn::actor::depthToNetwork(view, W, 20.0, two, 0, true);
  ASSERT_EQ(two.size(), 2u * W * H);
  for (int i = 0; i < W * H; ++i) {
    EXPECT_EQ(two[2 * i], one[i]) << "the depth channel as without the valid one, pixel " << i;
    EXPECT_EQ(two[2 * i + 1], std::isnan(depth[i]) ? 0 : 255) << "pixel " << i;
  }
  EXPECT_EQ(two[0], two[2 * 5]) << "no data and a far surface: alike in depth";
  EXPECT_NE(two[1], two[2 * 5 + 1]) << "... not in the valid channel";
  std::vector<uint8_t> small;  // shrunk by area: the share of valid pixels
  uav_dqn::actor::depthToNetwork(view, 4, 20.0, small, 0, true);
  ASSERT_EQ(small.size(), 32u);
  EXPECT_EQ(small[1], 64) << "input pixel (0, 0) has 1 of its 4 camera pixels with data: round(0.25 * 255)";
  EXPECT_EQ(small[2 * 1 + 1], 128) << "input pixel (0, 1): 2 of 4";
  EXPECT_EQ(small[2 * 5 + 1], 255);
  std::vector<uint8_t> filled;
  uav_dqn::actor::depthToNetwork(view, W, 20.0, filled, 2, true);
  EXPECT_EQ(filled[1], 0) << "the share is the camera's, before the holes are filled";
  uav_dqn::learner::NetworkConfig net;
  net.input = "depth", net.input_size = W, net.depth_valid_channel = true;
  EXPECT_EQ(net.channels(), 2);
  EXPECT_STREQ(net.encoding(), "8UC2");
  std::vector<uint8_t> through;
  uav_dqn::actor::networkInput(net, {}, view, through);
  EXPECT_EQ(through, two) << "networkInput gives the configuration's valid channel";
}

// An action as a velocity setpoint: the path it describes flown at speed_mps (the same curvature
// at any speed), each component within its limit.
TEST(Deploy, SetpointsFollowTheActionsPathWithinTheLimits) {
  uav_dqn::sim::ActionModel grid;  // 5 x 5, 0.4 m steps
  uav_dqn::deploy::SetpointLimits l;
  l.speed_mps = 0.5, l.max_speed_mps = 1.0, l.max_climb_mps = 0.5, l.max_yaw_rate_rad = 1.0;
  auto sp = uav_dqn::deploy::setpointFor(grid, 2 * 5 + 2, l);  // straight on
  EXPECT_DOUBLE_EQ(sp.vx, 0.5);
  EXPECT_DOUBLE_EQ(sp.vz, 0.0);
  EXPECT_DOUBLE_EQ(sp.yaw_rate, 0.0);
  sp = uav_dqn::deploy::setpointFor(grid, 4 * 5 + 4, l);  // climb 12 deg, yaw 21.3 deg to the left
  EXPECT_NEAR(sp.vx, 0.5 * std::cos(12 * M_PI / 180), 1e-9);
  EXPECT_NEAR(sp.vz, 0.5 * std::sin(12 * M_PI / 180), 1e-9);
  EXPECT_NEAR(sp.yaw_rate, 21.3 * M_PI / 180 * 0.5 / 0.4, 1e-9);  // 21.3 deg per 0.4 m at 0.5 m/s
  sp = uav_dqn::deploy::setpointFor(grid, 0, l);  // dive 12 deg, right 21.3 deg
  EXPECT_LT(sp.vz, 0.0);
  EXPECT_LT(sp.yaw_rate, 0.0);
  l.speed_mps = 5.0;  // faster than every limit
  sp = uav_dqn::deploy::setpointFor(grid, 4 * 5 + 4, l);
  EXPECT_DOUBLE_EQ(sp.vx, 1.0);
  EXPECT_DOUBLE_EQ(sp.vz, 0.5);
  EXPECT_DOUBLE_EQ(sp.yaw_rate, 1.0);
  EXPECT_THROW(uav_dqn::deploy::setpointFor(grid, 25, l), std::out_of_range);
  l.max_speed_mps = 0.0;
  EXPECT_THROW(l.validate(), std::invalid_argument);
  // In the local frame (MAVROS's default reading): the forward speed along the heading.
  const uav_dqn::deploy::Setpoint body{0.8, 0.2, 0.3};
  auto local = uav_dqn::deploy::toLocal(body, M_PI / 2);  // heading +y
  EXPECT_NEAR(local.vx, 0.0, 1e-12);
  EXPECT_NEAR(local.vy, 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(local.vz, 0.2);
  EXPECT_DOUBLE_EQ(local.yaw_rate, 0.3);
  local = uav_dqn::deploy::toLocal(body, -3 * M_PI / 4);
  EXPECT_NEAR(local.vx, -0.8 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(local.vy, -0.8 / std::sqrt(2.0), 1e-12);
}

// An action as a position setpoint: the next step's pose from the odometry pose, in the odometry
// frame (heading 90 deg: forward is +y), and the heading read back from a quaternion.
TEST(Deploy, TrainedViewCropsAWiderCameraToTheTrainingsFieldOfView) {
  using uav_dqn::deploy::trainedView;
  const double deg = M_PI / 180;
  // The same camera as in training (pedra: 320x180, 80 deg): all of it, at any resolution.
  const double f320 = 160 / std::tan(40 * deg);
  auto c = trainedView(320, 180, f320, f320, 159.5, 89.5, 80 * deg, 320, 180);
  EXPECT_EQ(c.x, 0);
  EXPECT_EQ(c.y, 0);
  EXPECT_EQ(c.width, 320);
  EXPECT_EQ(c.height, 180);
  EXPECT_FALSE(c.narrower);
  EXPECT_NEAR(c.hfov_rad, 80 * deg, 1e-9);
  c = trainedView(640, 360, 2 * f320, 2 * f320, 319.5, 179.5, 80 * deg, 320, 180);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 360);
  // A 120 deg camera of 1280x720: the central 80 deg, and the training's 16:9 of it.
  const double f = 640 / std::tan(60 * deg);
  c = trainedView(1280, 720, f, f, 639.5, 359.5, 80 * deg, 320, 180);
  const int w = static_cast<int>(std::lround(2 * f * std::tan(40 * deg)));
  EXPECT_EQ(c.width, w);
  EXPECT_EQ(c.height, static_cast<int>(std::lround(w * 180.0 / 320)));
  EXPECT_NEAR(c.x + 0.5 * c.width, 640.0, 0.51);  // centred on the principal point (within half a pixel)
  EXPECT_NEAR(c.y + 0.5 * c.height, 360.0, 0.51);
  EXPECT_FALSE(c.narrower);
  EXPECT_NEAR(c.hfov_rad, 120 * deg, 1e-9);
  // Centred on the principal point, kept inside the image.
  EXPECT_EQ(trainedView(1280, 720, f, f, 739.5, 359.5, 80 * deg, 320, 180).x, c.x + 100);
  EXPECT_EQ(trainedView(1280, 720, f, f, 1200.0, 359.5, 80 * deg, 320, 180).x, 1280 - w);
  // A narrower camera (a D435's 69 deg colour camera for an 87 deg training): all of it, flagged.
  const double f69 = 320 / std::tan(34.5 * deg);
  c = trainedView(640, 480, f69, f69, 319.5, 239.5, 87 * deg, 424, 240);
  EXPECT_TRUE(c.narrower);
  EXPECT_EQ(c.width, 640);
  EXPECT_THROW(trainedView(640, 480, 0.0, f69, 319.5, 239.5, 87 * deg, 424, 240), std::invalid_argument);
  EXPECT_THROW(trainedView(640, 480, NAN, f69, 319.5, 239.5, 87 * deg, 424, 240), std::invalid_argument);
  EXPECT_THROW(trainedView(0, 480, f69, f69, 319.5, 239.5, 87 * deg, 424, 240), std::invalid_argument);
}

TEST(Deploy, PositionSetpointIsTheNextStepsPose) {
  uav_dqn::sim::ActionModel grid;  // 5 x 5, 0.4 m steps
  const Eigen::Vector3d p(1.0, 2.0, 1.5);
  auto t = uav_dqn::deploy::poseTargetFor(grid, 2 * 5 + 2, p, M_PI / 2);  // straight on, facing +y
  EXPECT_NEAR(t.position.x(), 1.0, 1e-9);
  EXPECT_NEAR(t.position.y(), 2.4, 1e-9);
  EXPECT_NEAR(t.position.z(), 1.5, 1e-9);
  EXPECT_NEAR(t.yaw_rad, M_PI / 2, 1e-9);
  t = uav_dqn::deploy::poseTargetFor(grid, 4 * 5 + 4, p, 0.0);  // climb 12 deg, 21.3 deg to the left
  EXPECT_NEAR((t.position - p).norm(), 0.4, 1e-9);
  EXPECT_NEAR(t.position.z() - p.z(), 0.4 * std::sin(12 * M_PI / 180), 1e-9);
  EXPECT_GT(t.position.y(), p.y());  // left of +x is +y
  EXPECT_NEAR(t.yaw_rad, 21.3 * M_PI / 180, 1e-9);
  EXPECT_THROW(uav_dqn::deploy::poseTargetFor(grid, -1, p, 0.0), std::out_of_range);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(uav_dqn::deploy::yawOf(q), -2.0, 1e-9);  // a pitched body keeps its heading
}
