// Renderer: exact against OctoMap's own castRay, planar depth to the voxel face, NaN beyond range,
// camera intrinsics; images that do not give the distance away (lighting without distance or view
// terms, RGB beyond the depth range, texture at the hit point, ambient occlusion), supersampling,
// and the per-episode domain randomisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "sim/simulator.h"

using namespace uav_dqn::sim;

namespace {

const std::string kWorlds = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";

struct Agreement {
  size_t rays = 0, same_voxel = 0, depth_ok = 0;
};

// Compare every pixel of frames along random flights with castRay over the same rays.
Agreement compareWithCastRay(const World& world, int frames) {
  SimConfig cfg;
  cfg.camera.width = cfg.camera.height = 64;
  Simulator sim(world, cfg);
  const octomap::ColorOcTree& tree = *sim.world().tree;
  const CameraModel& cam = cfg.camera;
  std::vector<PixelHit> hits(cam.width * cam.height);
  std::vector<float> depth(cam.width * cam.height);
  std::mt19937 rng(3);
  Agreement a;
  int done = 0;
  // Start poses jittered off the voxel grid: a ray exactly along a voxel edge has two right
  // answers, and the worlds' starts lie on such edges.
  std::uniform_real_distribution<double> jitter(-0.03, 0.03);
  while (done < frames) {
    const StartPose& start = sim.starts()[std::uniform_int_distribution<size_t>(0, sim.starts().size() - 1)(rng)];
    sim.resetTo({start.position + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)), start.yaw_rad + jitter(rng)});
    for (int s = 0; s < 30 && done < frames; ++s) {
      if (sim.step(std::uniform_int_distribution<int>(0, 24)(rng)).collision) break;
      sim.render(depth.data(), nullptr, hits.data());
      const Eigen::Isometry3d T = sim.opticalPose();
      const Eigen::Vector3d o = T.translation();
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
          const Eigen::Vector3d d = T.linear() * Eigen::Vector3d((x - cam.cx()) / cam.fx(), (y - cam.cy()) / cam.fy(), 1);
          octomap::point3d end;
          const bool hit = tree.castRay(octomap::point3d(o.x(), o.y(), o.z()), octomap::point3d(d.x(), d.y(), d.z()),
                                        end, true, cam.max_range_m);
          const PixelHit& h = hits[y * cam.width + x];
          ++a.rays;
          if (!hit) {
            // castRay reports no hit beyond max range; so must we (a NaN depth).
            a.same_voxel += !h.hit;
            a.depth_ok += !h.hit && std::isnan(depth[y * cam.width + x]);
            continue;
          }
          if (!h.hit) continue;
          a.same_voxel += tree.coordToKey(end) == sim.mesh().grid.key(h.voxel);
          const double range_castray = (Eigen::Vector3d(end.x(), end.y(), end.z()) - o).norm();
          a.depth_ok += std::abs(range_castray - h.range_m) <= tree.getResolution();
        }
      ++done;
    }
  }
  return a;
}

}  // namespace

TEST(Render, MatchesCastRayOnEmbeddedAndGeneratedWorlds) {
  for (const std::string name : {"long_corridor", "compact_living_room", "random:11"}) {
    const Agreement a = compareWithCastRay(loadWorld(name, kWorlds), 40);
    const double voxel = double(a.same_voxel) / a.rays, depth = double(a.depth_ok) / a.rays;
    std::printf("%s: %zu rays, same voxel %.5f, depth within one voxel %.5f\n", name.c_str(), a.rays, voxel, depth);
    EXPECT_GE(voxel, 0.999) << name;
    EXPECT_GE(depth, 0.999) << name;
  }
}

namespace {

// A wall whose near face is the plane x = 5.0, in a world with room to look at it.
World wallWorld() {
  WorldSpec spec = parseWorldYaml(R"(
name: wall
resolution_m: 0.1
bounds: {min: [-1, -10, -10], max: [7, 10, 10]}
starts: [{position: [0, 0, 0], yaw_deg: 0}]
materials: {m: {color: [200, 200, 200], color2: [50, 50, 50], texture: checker, texture_scale_m: 0.5}}
solids: [{box: {min: [5.0, -6, -6], max: [5.2, 6, 6]}, material: m}]
)", "wall");
  return buildWorld(spec);
}

// The same wall in one flat colour, without jitter: any change of its pixels is lighting.
World plainWallWorld() {
  return buildWorld(parseWorldYaml(R"(
name: plain_wall
resolution_m: 0.1
bounds: {min: [-1, -10, -10], max: [7, 10, 10]}
starts: [{position: [0, 0, 0], yaw_deg: 0}]
materials: {m: {color: [160, 120, 80], noise: 0}}
solids: [{box: {min: [5.0, -6, -6], max: [5.2, 6, 6]}, material: m}]
)", "plain_wall"));
}

Eigen::Isometry3d lookingAlongX(const Eigen::Vector3d& at) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = at;
  T.linear() = Simulator::opticalInCameraLink().linear();
  return T;
}

}  // namespace

TEST(Render, PlanarDepthToTheVoxelFace) {
  const World w = wallWorld();
  auto mesh = std::make_shared<VoxelMesh>(VoxelMesh::build(*w.tree));
  Renderer r(mesh);
  CameraModel cam;
  cam.width = 33, cam.height = 21;
  std::vector<float> depth(cam.width * cam.height);
  std::vector<uint8_t> rgb(cam.width * cam.height * 3);
  r.render(lookingAlongX({0.0, 0.0, 0.0}), cam, depth.data(), rgb.data());
  // Planar depth (z in the optical frame) is 5.0 m at every pixel, centre and corners alike: the
  // face of the voxels, not their centres (5.05 m).
  for (float d : depth) EXPECT_NEAR(d, 5.0f, 1e-4f);
  // Textured: the checker shows in the image.
  int dark = 0, light = 0;
  for (size_t i = 0; i < rgb.size(); i += 3) (rgb[i] < 100 ? dark : light)++;
  EXPECT_GT(dark, 20);
  EXPECT_GT(light, 20);
}

TEST(Render, NanBeyondMaxRangeButColourToTheWorldsEnd) {
  const World w = plainWallWorld();
  Renderer r(std::make_shared<VoxelMesh>(VoxelMesh::build(*w.tree)));
  CameraModel cam;
  cam.width = cam.height = 8;
  cam.max_range_m = 4.0;
  std::vector<float> depth(64);
  std::vector<uint8_t> rgb(64 * 3), in_range(64 * 3);
  r.render(lookingAlongX({0.0, 0.0, 0.0}), cam, depth.data(), rgb.data());
  for (float d : depth) EXPECT_TRUE(std::isnan(d));
  // The wall 5 m away is past the depth range, yet the RGB image shows it as it does from within
  // range (no constant "far" colour for a policy to read).
  r.render(lookingAlongX({3.0, 0.0, 0.0}), cam, depth.data(), in_range.data());
  for (float d : depth) EXPECT_NEAR(d, 2.0f, 1e-4f);
  EXPECT_EQ(rgb, in_range);
  // Looking away from the wall: nothing at all.
  cam.max_range_m = 30.0;
  Eigen::Isometry3d back = lookingAlongX({0.0, 0.0, 0.0});
  back.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()) * back.linear();
  r.render(back, cam, depth.data(), nullptr);
  for (float d : depth) EXPECT_TRUE(std::isnan(d));
}

TEST(Render, CameraIntrinsics) {
  CameraModel cam;
  cam.width = 320, cam.height = 180, cam.hfov_rad = 80.0 * M_PI / 180.0;
  EXPECT_NEAR(cam.fx(), 160.0 / std::tan(40.0 * M_PI / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(cam.fx(), cam.fy());
  EXPECT_DOUBLE_EQ(cam.cx(), 159.5);
  EXPECT_DOUBLE_EQ(cam.cy(), 89.5);
  cam.hfov_rad = 0;
  EXPECT_THROW(cam.validate(), std::invalid_argument);
  // The edge pixel ray leaves at half the field of view (pixel centres at integers: the outer edge
  // of pixel 0 is at -0.5).
  cam.hfov_rad = 80.0 * M_PI / 180.0;
  EXPECT_NEAR(std::atan((cam.cx() + 0.5) / cam.fx()), 40.0 * M_PI / 180.0, 1e-12);
}

// No term of a pixel's colour depends on the distance to the camera or on the viewing angle: the
// same wall from 5 m, 1 m and at an angle gives the same colour.
TEST(Render, BrightnessIndependentOfDistanceAndViewingAngle) {
  const World w = plainWallWorld();
  Renderer r(std::make_shared<VoxelMesh>(VoxelMesh::build(*w.tree)));
  CameraModel cam;
  cam.width = cam.height = 16;
  std::vector<uint8_t> far(16 * 16 * 3), near(far.size()), oblique(far.size());
  r.render(lookingAlongX({0.0, 0.0, 0.0}), cam, nullptr, far.data());
  r.render(lookingAlongX({4.0, 0.0, 0.0}), cam, nullptr, near.data());
  Eigen::Isometry3d turned = lookingAlongX({1.0, 0.0, 0.0});
  turned.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) * turned.linear();
  r.render(turned, cam, nullptr, oblique.data());
  EXPECT_EQ(far, near);
  EXPECT_EQ(far, oblique);
  // And it is the lit material: 160, 120, 80 under the -x face's light.
  const std::array<float, 6> light = Appearance{}.faceLight();
  EXPECT_NEAR(far[0], 160 * light[0], 1.0);
  EXPECT_NEAR(far[1], 120 * light[0], 1.0);
}

// Faces towards the key light are brighter than faces away from it; the light, not the camera,
// decides.
TEST(Render, DirectionalLightAndAmbient) {
  Appearance a;
  a.light_azimuth_deg = 0.0, a.light_elevation_deg = 60.0, a.light_intensity = 0.5, a.ambient = 0.4;
  const std::array<float, 6> l = a.faceLight();  // index axis * 2 + (sign > 0)
  EXPECT_GT(l[1], l[0]);  // +x face (towards the light at azimuth 0) over -x
  EXPECT_GT(l[5], l[4]);  // floor tops (+z) over ceilings (-z)
  EXPECT_NEAR(l[4], 0.4, 1e-6);  // a ceiling sees only ambient light
  EXPECT_NEAR(l[5], 0.4 + 0.5 * std::sin(M_PI / 3) * (1 + Appearance::kFillRatio), 1e-6);
  EXPECT_NEAR(l[2], l[3], 1e-6);  // y faces: the light is in the x-z plane
}

// Ambient occlusion is baked per face cell when the mesh is built: the floor next to a wall is
// darker than the open floor.
TEST(Render, AmbientOcclusionDarkensCorners) {
  const World w = buildWorld(parseWorldYaml(R"(
name: corner
resolution_m: 0.1
bounds: {min: [-2, -2, -1], max: [3, 2, 3]}
starts: [{position: [0, 0, 1], yaw_deg: 0}]
materials: {m: {color: [200, 200, 200], noise: 0}}
solids:
  - {box: {min: [-2, -2, -1], max: [3, 2, -0.02]}, material: m}
  - {box: {min: [2, -2, -0.02], max: [2.5, 2, 3]}, material: m}
)", "corner"));
  const VoxelMesh mesh = VoxelMesh::build(*w.tree);
  int corner = -1, open = -1;
  for (const FaceRect& r : mesh.rects) {
    if (r.axis != 2 || r.sign != 1) continue;  // floor tops
    const int ua = 0, va = 1;
    for (int j = 0; j < r.h; ++j)
      for (int i = 0; i < r.w; ++i) {
        std::array<int, 3> vox{};
        vox[2] = r.slice, vox[ua] = r.u0 + i, vox[va] = r.v0 + j;
        const double x = mesh.voxelCenter(vox).x();
        const uint8_t ao = mesh.occlusion[r.color_offset + static_cast<size_t>(j) * r.w + i];
        if (std::abs(x - 1.95) < 0.01 && std::abs(mesh.voxelCenter(vox).y()) < 0.5) corner = ao;
        if (std::abs(x - 0.05) < 0.01 && std::abs(mesh.voxelCenter(vox).y()) < 0.5) open = ao;
      }
  }
  ASSERT_GE(corner, 0);
  ASSERT_GE(open, 0);
  EXPECT_EQ(open, 255);
  EXPECT_LT(corner, 255 * 0.95);
}

// The texture is evaluated at the hit point: a checker finer than the voxels shows inside one voxel's
// face (evaluated at voxel centres, each voxel would be one colour).
TEST(Render, TextureAtTheHitPoint) {
  const World w = buildWorld(parseWorldYaml(R"(
name: fine
resolution_m: 0.1
bounds: {min: [-1, -10, -10], max: [7, 10, 10]}
starts: [{position: [0, 0, 0], yaw_deg: 0}]
materials: {m: {color: [220, 220, 220], color2: [30, 30, 30], texture: checker, texture_scale_m: 0.025, noise: 0}}
solids: [{box: {min: [5.0, -6, -6], max: [5.2, 6, 6]}, material: m}]
)", "fine"));
  auto mesh = std::make_shared<VoxelMesh>(VoxelMesh::build(*w.tree));
  mesh->assignMaterials(*w.spec);
  ASSERT_EQ(mesh->materials.size(), 1u);
  ASSERT_EQ(std::count(mesh->material.begin(), mesh->material.end(), VoxelMesh::kNoMaterial), 0);
  Renderer r(mesh);
  CameraModel cam;
  cam.width = cam.height = 64;
  cam.hfov_rad = 10.0 * M_PI / 180.0;  // about 0.5 m of wall: several pixels per voxel
  std::vector<uint8_t> rgb(64 * 64 * 3);
  std::vector<PixelHit> hits(64 * 64);
  r.render(lookingAlongX({2.0, 0.05, 0.05}), cam, nullptr, rgb.data(), hits.data());
  const auto [lo, hi] = std::minmax_element(rgb.begin(), rgb.end());
  const int middle = (*lo + *hi) / 2;
  std::map<std::array<int, 3>, std::pair<int, int>> per_voxel;  // dark, light pixels
  for (size_t i = 0; i < hits.size(); ++i) {
    ASSERT_TRUE(hits[i].hit);
    auto& c = per_voxel[hits[i].voxel];
    (rgb[3 * i] < middle ? c.first : c.second)++;
  }
  int mixed = 0;
  for (const auto& [voxel, c] : per_voxel) mixed += c.first > 0 && c.second > 0;
  EXPECT_GT(mixed, static_cast<int>(per_voxel.size()) / 2);
}

// 2x2 supersampling averages four RGB rays per pixel (edges of a fine texture get mixed values);
// depth stays the centre ray's.
TEST(Render, SupersamplingAveragesRgbOnly) {
  const World w = wallWorld();
  auto mesh = std::make_shared<VoxelMesh>(VoxelMesh::build(*w.tree));
  mesh->assignMaterials(*w.spec);
  Renderer r(mesh);
  CameraModel cam;
  cam.width = cam.height = 40;
  std::vector<float> d1(40 * 40), d2(d1.size());
  std::vector<uint8_t> c1(40 * 40 * 3), c2(c1.size());
  r.render(lookingAlongX({0.3, 0.01, 0.02}), cam, d1.data(), c1.data());
  cam.supersample = 2;
  r.render(lookingAlongX({0.3, 0.01, 0.02}), cam, d2.data(), c2.data());
  EXPECT_EQ(d1, d2);
  auto levels = [](const std::vector<uint8_t>& c) {
    std::set<int> s;
    for (size_t i = 0; i < c.size(); i += 3) s.insert(c[i] / 8);
    return s.size();
  };
  EXPECT_GT(levels(c2), levels(c1));
  cam.supersample = 3;
  EXPECT_THROW(cam.validate(), std::invalid_argument);
}

// Domain randomisation: each draw's look is a function of (seed, draw) within the ranges; off, every
// episode looks the same.
TEST(Render, RandomisedLooksPerEpisode) {
  AppearanceRanges ranges;
  ranges.enabled = true;
  ranges.exposure = {0.75, 1.3};
  ranges.light_elevation_deg = {25.0, 80.0};
  ranges.material_gain = {0.75, 1.25};
  ranges.noise_std = {0.0, 0.03};
  const Appearance fixed;
  const Appearance a = drawAppearance(fixed, ranges, 3, 7, 4), b = drawAppearance(fixed, ranges, 3, 7, 4);
  const Appearance c = drawAppearance(fixed, ranges, 3, 8, 4);
  EXPECT_EQ(a.exposure, b.exposure);
  EXPECT_EQ(a.material_gain, b.material_gain);
  EXPECT_NE(a.exposure, c.exposure);
  EXPECT_GE(a.exposure, 0.75);
  EXPECT_LE(a.exposure, 1.3);
  EXPECT_EQ(a.material_gain.size(), 4u);
  EXPECT_EQ(a.light_intensity, fixed.light_intensity);  // a range lo == hi keeps the value
  ranges.enabled = false;
  EXPECT_EQ(drawAppearance(fixed, ranges, 3, 7, 4).exposure, fixed.exposure);
  ranges.gamma = {2.0, 1.0};
  EXPECT_THROW(ranges.validate(), std::invalid_argument);

  // In the simulator: draw 5 looks the same whenever it is drawn, whatever came before; the same
  // pose in another episode looks different; without randomisation all episodes look alike.
  SimConfig cfg;
  cfg.camera.width = cfg.camera.height = 32;
  cfg.randomization = AppearanceRanges{};
  cfg.randomization.enabled = true;
  cfg.randomization.exposure = {0.6, 1.4};
  cfg.randomization.material_gain = {0.7, 1.3};
  Simulator sim(loadWorld("long_corridor", kWorlds), cfg);
  std::vector<uint8_t> first(32 * 32 * 3), again(first.size());
  sim.resetDrawn(5);
  sim.render(nullptr, first.data());
  const double exposure = sim.appearance().exposure;
  sim.resetDrawn(6);
  EXPECT_NE(sim.appearance().exposure, exposure);
  sim.resetDrawn(5);
  sim.render(nullptr, again.data());
  EXPECT_EQ(first, again);
  const StartPose start = sim.starts()[0];
  sim.resetTo(start);
  sim.render(nullptr, first.data());
  sim.resetTo(start);
  sim.render(nullptr, again.data());
  EXPECT_NE(first, again);
  cfg.randomization.enabled = false;
  Simulator plain(loadWorld("long_corridor", kWorlds), cfg);
  plain.resetTo(start);
  plain.render(nullptr, first.data());
  plain.resetTo(start);
  plain.render(nullptr, again.data());
  EXPECT_EQ(first, again);
}

namespace {

// The blur written the plain way, pixel by pixel: the oracle for blurRgb's row-wise passes.
std::vector<uint8_t> blurPerPixel(std::vector<uint8_t> rgb, int width, int height, double sigma_px) {
  if (!(sigma_px > 0.05)) return rgb;
  const int radius = std::max(1, static_cast<int>(std::ceil(2.5 * sigma_px)));
  std::vector<float> kernel(2 * radius + 1);
  float sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += kernel[i + radius] = std::exp(-0.5f * i * i / (sigma_px * sigma_px));
  for (float& k : kernel) k /= sum;
  std::vector<float> tmp(rgb.size());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) {
        float acc = 0;
        for (int i = -radius; i <= radius; ++i)
          acc += kernel[i + radius] * rgb[(static_cast<size_t>(y) * width + std::clamp(x + i, 0, width - 1)) * 3 + c];
        tmp[(static_cast<size_t>(y) * width + x) * 3 + c] = acc;
      }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) {
        float acc = 0;
        for (int i = -radius; i <= radius; ++i)
          acc += kernel[i + radius] * tmp[(static_cast<size_t>(std::clamp(y + i, 0, height - 1)) * width + x) * 3 + c];
        rgb[(static_cast<size_t>(y) * width + x) * 3 + c] = static_cast<uint8_t>(std::clamp(acc + 0.5f, 0.0f, 255.0f));
      }
  return rgb;
}

}  // namespace

TEST(Render, BlurEqualsThePerPixelBlur) {
  std::mt19937 rng(3);
  for (const auto& [w, h] : {std::pair{320, 180}, std::pair{1, 7}, std::pair{5, 1}, std::pair{2, 3}, std::pair{103, 103}})
    for (const double sigma : {0.04, 0.3, 0.61, 1.0, 2.7}) {
      std::vector<uint8_t> img(static_cast<size_t>(w) * h * 3);
      for (uint8_t& v : img) v = static_cast<uint8_t>(rng());
      std::vector<uint8_t> fast = img;
      blurRgb(fast.data(), w, h, sigma);
      EXPECT_EQ(fast, blurPerPixel(img, w, h, sigma)) << w << "x" << h << " sigma " << sigma;
    }
}

TEST(Render, CameraNoiseAndBlur) {
  std::vector<uint8_t> img(100 * 100 * 3, 128);
  std::vector<uint8_t> copy = img;
  addNoise(img.data(), img.size(), 0.03, 42);
  double sum = 0, sq = 0;
  for (uint8_t v : img) sum += v - 128.0, sq += (v - 128.0) * (v - 128.0);
  const double mean = sum / img.size(), sd = std::sqrt(sq / img.size() - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(sd, 0.03 * 255, 0.03 * 255 * 0.05);
  std::vector<uint8_t> again = copy;
  addNoise(again.data(), again.size(), 0.03, 42);
  EXPECT_EQ(img, again);  // reproducible from its seed
  blurRgb(copy.data(), 100, 100, 1.0);
  EXPECT_EQ(copy, std::vector<uint8_t>(copy.size(), 128));  // a flat image stays flat
  // A one-pixel line spreads out: its peak falls, its neighbours rise.
  std::vector<uint8_t> line(20 * 20 * 3, 0);
  for (int y = 0; y < 20; ++y)
    for (int c = 0; c < 3; ++c) line[(y * 20 + 10) * 3 + c] = 200;
  blurRgb(line.data(), 20, 20, 1.0);
  EXPECT_LT(line[(10 * 20 + 10) * 3], 200);
  EXPECT_GT(line[(10 * 20 + 11) * 3], 0);
}
