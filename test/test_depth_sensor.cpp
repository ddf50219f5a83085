// The depth camera model (sim/depth_sensor.h): range limits, noise growing with z^2, holes at depth
// edges and on a share of surface patches, millimetre quantisation with 0 = no data, per-episode
// draws within ranges, reproducibility; and the simulator's renderSensor against its true depth.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "sim/camera_preset.h"
#include "sim/depth_sensor.h"
#include "sim/simulator.h"

using namespace uav_dqn::sim;

namespace {

const std::string kWorlds = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";

DepthSensorConfig clean() {  // no noise, no holes: range and quantisation only
  DepthSensorConfig c;
  c.enabled = true;
  c.noise_per_m2 = 0.0, c.edge_dropout = 0.0, c.surface_dropout = 0.0;
  return c;
}

std::vector<PixelHit> hitsOf(int n, int voxel_step) {  // pixel i hits voxel (i * voxel_step, 0, 0)
  std::vector<PixelHit> hits(n);
  for (int i = 0; i < n; ++i) hits[i].hit = true, hits[i].voxel = {i * voxel_step, 0, 0};
  return hits;
}

struct Moments {
  double mean = 0, sd = 0;
};

Moments readings(double z, const DepthSensorConfig& c, int n = 40000) {
  std::vector<float> depth(n, static_cast<float>(z));
  std::vector<uint16_t> out(n);
  senseDepth(depth.data(), nullptr, n, 1, c, 0.1, 0, 7, out.data());
  double s = 0, s2 = 0;
  for (uint16_t mm : out) {
    EXPECT_GT(mm, 0);
    s += mm * 1e-3, s2 += mm * 1e-3 * mm * 1e-3;
  }
  const double mean = s / n;
  return {mean, std::sqrt(std::max(0.0, s2 / n - mean * mean))};
}

}  // namespace

TEST(DepthSensor, RangeLimitsAndMillimetresWithZeroAsNoData) {
  const DepthSensorConfig c = clean();
  const std::vector<float> depth = {0.05f, 0.12f, 1.23456f, 9.9994f, 10.5f, NAN, 3.0f};
  std::vector<uint16_t> out(depth.size(), 777);
  senseDepth(depth.data(), nullptr, static_cast<int>(depth.size()), 1, c, 0.1, 0, 1, out.data());
  EXPECT_EQ(out[0], 0) << "nearer than min_range_m: no data";
  EXPECT_EQ(out[1], 120);
  EXPECT_EQ(out[2], 1235) << "rounded to the millimetre";
  EXPECT_EQ(out[3], 9999);
  EXPECT_EQ(out[4], 0) << "farther than max_range_m: no data";
  EXPECT_EQ(out[5], 0) << "nothing hit: no data";
  EXPECT_EQ(out[6], 3000);
}

TEST(DepthSensor, NoiseIsUnbiasedAndGrowsWithTheSquareOfTheDistance) {
  DepthSensorConfig c = clean();
  c.noise_per_m2 = 0.01;
  const Moments at1 = readings(1.0, c), at2 = readings(2.0, c), at4 = readings(4.0, c);
  EXPECT_NEAR(at1.sd, 0.01, 0.0012);  // quantisation adds 0.29 mm in quadrature
  EXPECT_NEAR(at2.sd, 0.04, 0.0015);
  EXPECT_NEAR(at4.sd, 0.16, 0.004);
  EXPECT_NEAR(at4.sd / at2.sd, 4.0, 0.2) << "z^2, not z";
  EXPECT_NEAR(at1.mean, 1.0, 0.0005);
  EXPECT_NEAR(at4.mean, 4.0, 0.005);
}

TEST(DepthSensor, HolesAtDepthEdgesOnly) {
  const int w = 40, h = 10;
  std::vector<float> depth(w * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) depth[v * w + u] = u < w / 2 ? 1.0f : 3.0f;  // one edge between u = 19 and 20
  DepthSensorConfig c = clean();
  c.edge_dropout = 1.0;
  std::vector<uint16_t> out(w * h);
  senseDepth(depth.data(), nullptr, w, h, c, 0.1, 0, 3, out.data());
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const bool edge = u == w / 2 - 1 || u == w / 2;
      EXPECT_EQ(out[v * w + u] == 0, edge) << "pixel " << u << "," << v;
    }
  c.edge_dropout = 0.5;  // about half of the edge pixels
  int holes = 0;
  for (uint64_t frame = 0; frame < 50; ++frame) {
    senseDepth(depth.data(), nullptr, w, h, c, 0.1, 0, frame, out.data());
    for (int v = 0; v < h; ++v) holes += (out[v * w + w / 2] == 0) + (out[v * w + w / 2 - 1] == 0);
  }
  EXPECT_NEAR(holes / (50.0 * 2 * h), 0.5, 0.08);
  // A jump under edge_jump is a slanted surface, not an edge.
  for (int u = 0; u < w; ++u) depth[u] = 1.0f + 0.05f * u;
  c.edge_dropout = 1.0;
  senseDepth(depth.data(), nullptr, w, 1, c, 0.1, 0, 3, out.data());
  for (int u = 0; u < w; ++u) EXPECT_GT(out[u], 0) << u;
}

TEST(DepthSensor, ASharePatchesOfTheWorldReturnNothingTheSameEveryFrame) {
  const int n = 4000;
  const std::vector<float> depth(n, 2.0f);
  const std::vector<PixelHit> hits = hitsOf(n, 4);  // 0.1 m voxels, 0.4 m patches: one patch a pixel
  DepthSensorConfig c = clean();
  c.surface_dropout = 0.2;
  std::vector<uint16_t> a(n), b(n);
  senseDepth(depth.data(), hits.data(), n, 1, c, 0.1, 11, 1, a.data());
  senseDepth(depth.data(), hits.data(), n, 1, c, 0.1, 11, 2, b.data());
  int holes = 0;
  for (int i = 0; i < n; ++i) {
    holes += a[i] == 0;
    EXPECT_EQ(a[i] == 0, b[i] == 0) << "a surface's hole does not move between frames (pixel " << i << ")";
  }
  EXPECT_NEAR(holes / static_cast<double>(n), 0.2, 0.03);
  // Voxels of one patch share its fate: 4 voxels a patch.
  const std::vector<PixelHit> fine = hitsOf(n, 1);
  senseDepth(depth.data(), fine.data(), n, 1, c, 0.1, 11, 1, a.data());
  for (int i = 0; i + 3 < n; i += 4)
    for (int k = 1; k < 4; ++k) EXPECT_EQ(a[i] == 0, a[i + k] == 0) << i;
  c.surface_dropout = 0.0;
  senseDepth(depth.data(), hits.data(), n, 1, c, 0.1, 11, 1, a.data());
  for (uint16_t mm : a) EXPECT_EQ(mm, 2000);
}

TEST(DepthSensor, ReproducibleFromTheFrameSeed) {
  const int n = 500;
  std::vector<float> depth(n);
  for (int i = 0; i < n; ++i) depth[i] = 0.5f + 0.01f * i;
  DepthSensorConfig c;
  c.enabled = true;
  std::vector<uint16_t> a(n), b(n), other(n);
  senseDepth(depth.data(), nullptr, n, 1, c, 0.1, 0, 42, a.data());
  senseDepth(depth.data(), nullptr, n, 1, c, 0.1, 0, 42, b.data());
  senseDepth(depth.data(), nullptr, n, 1, c, 0.1, 0, 43, other.data());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
}

TEST(DepthSensor, DrawsWithinTheRangesFromSeedAndDrawOnly) {
  DepthSensorConfig nominal;
  nominal.enabled = true;
  DepthSensorRanges r;
  EXPECT_EQ(drawDepthSensor(nominal, r, 1, 5).noise_per_m2, nominal.noise_per_m2) << "disabled: the nominal model";
  r.enabled = true;
  r.noise_per_m2 = {0.004, 0.016}, r.edge_dropout = {0.4, 1.0}, r.surface_dropout = {0.0, 0.12};
  std::set<double> noises;
  for (uint64_t draw = 0; draw < 200; ++draw) {
    const DepthSensorConfig d = drawDepthSensor(nominal, r, 1, draw);
    EXPECT_GE(d.noise_per_m2, 0.004);
    EXPECT_LE(d.noise_per_m2, 0.016);
    EXPECT_GE(d.edge_dropout, 0.4);
    EXPECT_LE(d.edge_dropout, 1.0);
    EXPECT_GE(d.surface_dropout, 0.0);
    EXPECT_LE(d.surface_dropout, 0.12);
    EXPECT_EQ(d.min_range_m, nominal.min_range_m);
    noises.insert(d.noise_per_m2);
  }
  EXPECT_GT(noises.size(), 190u) << "every draw its own sensor";
  EXPECT_EQ(drawDepthSensor(nominal, r, 1, 9).noise_per_m2, drawDepthSensor(nominal, r, 1, 9).noise_per_m2);
  EXPECT_NE(drawDepthSensor(nominal, r, 1, 9).noise_per_m2, drawDepthSensor(nominal, r, 2, 9).noise_per_m2);
}

TEST(DepthSensor, RefusesBadParameters) {
  auto refused = [](auto change) {
    DepthSensorConfig c;
    change(c);
    EXPECT_THROW(c.validate(), std::invalid_argument);
  };
  refused([](DepthSensorConfig& c) { c.max_range_m = c.min_range_m; });
  refused([](DepthSensorConfig& c) { c.max_range_m = 70.0; });  // past 16-bit millimetres
  refused([](DepthSensorConfig& c) { c.noise_per_m2 = NAN; });
  refused([](DepthSensorConfig& c) { c.edge_dropout = 1.5; });
  refused([](DepthSensorConfig& c) { c.surface_dropout = -0.1; });
  refused([](DepthSensorConfig& c) { c.surface_patch_m = 0.0; });
  DepthSensorRanges r;
  r.noise_per_m2 = {0.02, 0.01};
  EXPECT_THROW(r.validate(), std::invalid_argument);
  SimConfig cfg;
  cfg.depth_sensor.edge_jump = 0.0;
  EXPECT_THROW(cfg.validate(), std::invalid_argument) << "the simulator checks its sensor";
}

TEST(DepthSensor, TheSimulatorsSensorImageFollowsItsTrueDepth) {
  SimConfig cfg;
  cfg.camera.width = 160, cfg.camera.height = 90;
  cfg.depth_sensor.enabled = true;
  Simulator sim(loadWorld("long_corridor", kWorlds), cfg);
  sim.reset(0);
  const size_t n = static_cast<size_t>(cfg.camera.width) * cfg.camera.height;
  std::vector<float> truth(n), rendered(n);
  std::vector<uint16_t> mm(n);
  sim.renderSensor(mm.data(), truth.data());
  sim.render(rendered.data(), nullptr);
  size_t valid = 0, holes_in_range = 0, in_range = 0;
  for (size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(truth[i] == rendered[i] || (std::isnan(truth[i]) && std::isnan(rendered[i]))) << "the true depth, as render() gives it";
    const bool range = std::isfinite(truth[i]) && truth[i] >= cfg.depth_sensor.min_range_m && truth[i] <= cfg.depth_sensor.max_range_m;
    in_range += range;
    if (!range) {
      EXPECT_EQ(mm[i], 0) << "no data outside the range, pixel " << i;
      continue;
    }
    if (mm[i] == 0) {
      ++holes_in_range;
      continue;
    }
    ++valid;
    const double sigma = cfg.depth_sensor.noise_per_m2 * truth[i] * truth[i];
    EXPECT_LT(std::abs(mm[i] * 1e-3 - truth[i]), 6 * sigma + 0.001) << "pixel " << i;
  }
  ASSERT_GT(in_range, n / 2);
  EXPECT_GT(valid, in_range * 3 / 4) << "holes are the exception";
  EXPECT_GT(holes_in_range, 0u) << "but there are some (edges, dark patches)";
  // The same frame again: the same image (reproducible).
  std::vector<uint16_t> again(n);
  sim.renderSensor(again.data());
  EXPECT_EQ(mm, again);
  // Training's draws: every episode its own sensor, within the ranges.
  cfg.depth_sensor_ranges.enabled = true;
  cfg.depth_sensor_ranges.noise_per_m2 = {0.004, 0.016};
  Simulator drawn(loadWorld("long_corridor", kWorlds), cfg);
  std::set<double> noises;
  for (int e = 0; e < 5; ++e) {
    drawn.reset(-1);
    noises.insert(drawn.depthSensor().noise_per_m2);
    EXPECT_GE(drawn.depthSensor().noise_per_m2, 0.004);
    EXPECT_LE(drawn.depthSensor().noise_per_m2, 0.016);
  }
  EXPECT_EQ(noises.size(), 5u);
}

TEST(DepthSensor, TheD435PresetFileHoldsACameraAndItsSensor) {
  const CameraPreset d435 = loadCameraPreset(cameraPresetPath("d435"));
  EXPECT_EQ(d435.camera.width, 424);
  EXPECT_EQ(d435.camera.height, 240);
  EXPECT_NEAR(d435.camera.hfov_rad * 180.0 / M_PI, 87.0, 1e-9);
  EXPECT_TRUE(d435.depth_sensor.enabled);
  EXPECT_LT(d435.sensor_ranges.noise_per_m2.first, d435.depth_sensor.noise_per_m2);
  EXPECT_GT(d435.sensor_ranges.noise_per_m2.second, d435.depth_sensor.noise_per_m2);
  const CameraPreset pedra = loadCameraPreset(cameraPresetPath("pedra"));
  EXPECT_FALSE(pedra.depth_sensor.enabled) << "the paper's camera sees the true depth";
  EXPECT_EQ(pedra.camera.width, 320);
  EXPECT_THROW(loadCameraPreset(cameraPresetPath("no_such_camera")), std::exception);
}
