// Renderer: exact against OctoMap's own castRay, planar depth to the voxel face, NaN beyond range,
// camera intrinsics, shading.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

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
  // Nearer surfaces are brighter than farther ones (distance shading): same wall from 4 m closer.
  std::vector<uint8_t> near(rgb.size());
  r.render(lookingAlongX({4.0, 0.0, 0.0}), cam, depth.data(), near.data());
  EXPECT_NEAR(depth[cam.width * (cam.height / 2) + cam.width / 2], 1.0f, 1e-4f);
  long sum_far = 0, sum_near = 0;
  for (size_t i = 0; i < rgb.size(); ++i) sum_far += rgb[i], sum_near += near[i];
  EXPECT_GT(sum_near, sum_far);
}

TEST(Render, NanBeyondMaxRange) {
  const World w = wallWorld();
  Renderer r(std::make_shared<VoxelMesh>(VoxelMesh::build(*w.tree)));
  CameraModel cam;
  cam.width = cam.height = 8;
  cam.max_range_m = 4.0;
  std::vector<float> depth(64);
  r.render(lookingAlongX({0.0, 0.0, 0.0}), cam, depth.data(), nullptr);
  for (float d : depth) EXPECT_TRUE(std::isnan(d));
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
