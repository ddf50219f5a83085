// Collision (Bullet sweep, bounds) and the action model's geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sim/simulator.h"

using namespace uav_dqn::sim;

namespace {

// A 0.1 m thin wall at x in [2.0, 2.1] and free space around it.
World thinWall() {
  return buildWorld(parseWorldYaml(R"(
name: thin
resolution_m: 0.1
bounds: {min: [-3, -3, -3], max: [5, 3, 3]}
starts: [{position: [1.5, 0, 0], yaw_deg: 0}, {position: [-2, 0, 0], yaw_deg: 180}]
materials: {m: {color: [90, 90, 90]}}
solids: [{box: {min: [2.0, -2, -2], max: [2.1, 2, 2]}, material: m}]
)", "thin"));
}

// These worlds put the drone in front of a wall on purpose: no minimum view for their starts.
SimConfig closeToWalls() {
  SimConfig cfg;
  cfg.start_min_view_m = 0.0;
  return cfg;
}

}  // namespace

TEST(Collision, SweepThroughThinWallCollides) {
  const World w = thinWall();
  const VoxelMesh mesh = VoxelMesh::build(*w.tree);
  const CollisionWorld c(mesh, 0.05);
  // Both end points are free, the wall lies between them.
  EXPECT_FALSE(c.blocked({1.8, 0, 0}));
  EXPECT_FALSE(c.blocked({2.3, 0, 0}));
  const auto s = c.sweep({1.8, 0, 0}, {2.3, 0, 0});
  EXPECT_TRUE(s.hit);
  // The body (radius 0.05) touches the face x = 2.0 when its centre reaches x = 1.95.
  EXPECT_NEAR(1.8 + s.fraction * 0.5, 1.95, 0.01);
  // Free flight parallel to the wall does not collide.
  EXPECT_FALSE(c.sweep({1.8, -1, 0}, {1.8, 1, 0}).hit);
  EXPECT_FALSE(c.sweep({-2, 0, 0}, {-1, 0.5, 0.5}).hit);
  EXPECT_TRUE(c.blocked({2.05, 0, 0}));   // inside the wall
  EXPECT_TRUE(c.blocked({1.97, 0, 0}));   // touching it
}

TEST(Collision, SimulatorStopsAtTheWallAndAtTheBounds) {
  SimConfig cfg = closeToWalls();
  cfg.body_radius_m = 0.1;
  cfg.camera_offset_m = {0.05, 0.0, 0.0};  // inside the smaller body
  Simulator sim(thinWall(), cfg);
  EXPECT_THROW(sim.step(12), std::logic_error);  // before the first reset
  sim.reset(0);                                  // x = 1.5, facing the wall
  const int straight = 12;                       // climb 0, yaw 0
  EXPECT_FALSE(sim.step(straight).collision);    // 1.9
  const DroneState& s = sim.step(straight);      // would end at 2.3, beyond the wall
  EXPECT_TRUE(s.collision);
  EXPECT_FALSE(s.out_of_bounds);
  EXPECT_LT(s.position.x(), 1.9 + 1e-9);         // stopped before the face, body radius 0.1
  EXPECT_GT(s.position.x(), 1.85);

  sim.reset(1);  // x = -2, facing -x: the bounds at x = -3
  bool out = false;
  for (int i = 0; i < 5 && !out; ++i) out = sim.step(straight).out_of_bounds;
  EXPECT_TRUE(out);
  EXPECT_TRUE(sim.state().collision);
  EXPECT_TRUE(sim.world().bounds.contains(sim.state().position));
}

TEST(ActionModel, GeometryOfEveryAction) {
  const ActionModel m;
  ASSERT_EQ(m.size(), 25);
  const double yaw0 = 0.3;
  for (int i = 0; i < m.size(); ++i) {
    const ActionModel::Motion mo = m.apply(i, yaw0);
    const double climb = m.climb_deg[i / 5] * M_PI / 180, dyaw = m.yaw_deg[i % 5] * M_PI / 180;
    EXPECT_NEAR(mo.displacement.norm(), 0.4, 1e-12) << i;
    EXPECT_NEAR(std::asin(mo.displacement.z() / 0.4), climb, 1e-12) << i;
    EXPECT_NEAR(mo.yaw_rad, yaw0 + dyaw, 1e-12) << i;
    EXPECT_NEAR(std::atan2(mo.displacement.y(), mo.displacement.x()), yaw0 + dyaw, 1e-12) << i;
  }
  // Index 12 is straight ahead; 0 is down-right, 24 up-left (REP 103: positive yaw turns left).
  EXPECT_EQ(m.describe(12), "climb +0.0 deg, yaw +0.0 deg");
  EXPECT_LT(m.apply(0, 0).displacement.z(), 0);
  EXPECT_LT(m.apply(0, 0).displacement.y(), 0);
  EXPECT_GT(m.apply(24, 0).displacement.z(), 0);
  EXPECT_GT(m.apply(24, 0).displacement.y(), 0);
}

TEST(ActionModel, OutOfRangeIsRefusedAndTheDroneDoesNotMove) {
  Simulator sim(thinWall(), closeToWalls());
  sim.reset(0);
  const DroneState before = sim.state();
  try {
    sim.step(25);
    FAIL() << "no exception";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("action index 25"), std::string::npos);
  }
  EXPECT_THROW(sim.step(-1), std::out_of_range);
  EXPECT_EQ(sim.state().position, before.position);
  EXPECT_EQ(sim.state().step, before.step);
  EXPECT_EQ(sim.state().tick, before.tick);
  ActionModel bad;
  bad.step_m = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = ActionModel{};
  bad.climb_deg.clear();
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Simulator, ResetPosesAndSimTime) {
  Simulator sim(thinWall(), closeToWalls());
  const double t0 = sim.simTime();
  sim.reset(1);  // 1 m of free space ahead
  EXPECT_EQ(sim.state().episode, 1u);
  EXPECT_NEAR(sim.simTime() - t0, 0.1, 1e-12);
  sim.step(12);
  EXPECT_EQ(sim.state().step, 1u);
  EXPECT_NEAR(sim.state().distance_m, 0.4, 1e-12);
  EXPECT_THROW(sim.reset(7), std::out_of_range);
  EXPECT_THROW(sim.resetTo({Eigen::Vector3d(2.05, 0, 0), 0}), std::invalid_argument);  // in the wall
  EXPECT_THROW(sim.resetTo({Eigen::Vector3d(9, 0, 0), 0}), std::invalid_argument);     // outside
  EXPECT_EQ(sim.state().episode, 1u);  // refused resets change nothing
  sim.resetTo({Eigen::Vector3d(0, 1, 0), 1.0});
  EXPECT_EQ(sim.state().episode, 2u);
  EXPECT_EQ(sim.state().step, 0u);
  EXPECT_DOUBLE_EQ(sim.state().distance_m, 0.0);
  // Seeded random starts: two simulators with one seed pick the same sequence.
  SimConfig cfg = closeToWalls();
  cfg.seed = 9;
  Simulator a(thinWall(), cfg), b(thinWall(), cfg);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.reset(-1).position, b.reset(-1).position);
}

TEST(Simulator, DrawnStartsDependOnSeedAndDrawOnly) {
  SimConfig cfg = closeToWalls();
  cfg.seed = 9;
  cfg.start_jitter_m = 0.5;
  cfg.start_jitter_yaw_deg = 20;
  Simulator a(thinWall(), cfg), b(thinWall(), cfg);
  // b has been reset, stepped and refused a reset before: draw 3 is still draw 3.
  b.reset(0);
  b.step(12);
  EXPECT_THROW(b.resetTo({Eigen::Vector3d(2.05, 0, 0), 0}), std::invalid_argument);
  b.resetDrawn(7);
  for (uint64_t draw : {3u, 0u, 11u}) {
    const DroneState sa = a.resetDrawn(draw), sb = b.resetDrawn(draw);
    EXPECT_EQ(sa.position, sb.position) << "draw " << draw;
    EXPECT_EQ(sa.yaw_rad, sb.yaw_rad) << "draw " << draw;
  }
  // Random starts follow the episode counter: the same episode, the same start.
  Simulator c(thinWall(), cfg), d(thinWall(), cfg);
  c.reset(-1);
  d.resetDrawn(1);
  EXPECT_EQ(c.state().position, d.state().position);
  // Every draw is jittered within the configured bounds around one of the starts, and free.
  std::set<std::pair<double, double>> distinct;
  for (uint64_t draw = 0; draw < 50; ++draw) {
    const StartPose p = a.drawStart(draw);
    double best = 1e9;
    for (const StartPose& s : a.starts()) {
      if ((p.position - s.position).head<2>().norm() <= 0.5 + 1e-9 && p.position.z() == s.position.z() &&
          std::abs(std::remainder(p.yaw_rad - s.yaw_rad, 2 * M_PI)) <= 20 * M_PI / 180 + 1e-9)
        best = 0;
    }
    EXPECT_EQ(best, 0) << "draw " << draw << " is not a jittered start";
    EXPECT_FALSE(a.collision().blocked(p.position));
    distinct.insert({p.position.x(), p.position.y()});
  }
  EXPECT_GT(distinct.size(), 45u);  // independent samples, not two poses repeated
  // Without jitter a draw is one of the starts exactly.
  Simulator e(thinWall(), closeToWalls());
  const StartPose p = e.drawStart(5);
  EXPECT_TRUE(p.position == e.starts()[0].position || p.position == e.starts()[1].position);
}

TEST(Simulator, ReachOfAStartComesFromTheWorldLessTheJitter) {
  World w = buildWorld(parseWorldYaml(R"(
name: reach
resolution_m: 0.1
bounds: {min: [-3, -3, -3], max: [5, 3, 3]}
starts: [{position: [1.5, 0, 0], yaw_deg: 0, reach_m: 12}]
materials: {m: {color: [90, 90, 90]}}
solids: [{box: {min: [2.0, -2, -2], max: [2.1, 2, 2]}, material: m}]
)", "reach"));
  SimConfig cfg = closeToWalls();
  cfg.start_jitter_m = 0.5;
  Simulator sim(w, cfg);
  sim.reset(0);
  EXPECT_DOUBLE_EQ(sim.reach(), 12.0);
  sim.resetDrawn(2);
  EXPECT_DOUBLE_EQ(sim.reach(), 11.5);
  sim.resetTo({Eigen::Vector3d(0, 1, 0), 0});
  EXPECT_DOUBLE_EQ(sim.reach(), 0.0);  // a given pose: unknown
  EXPECT_THROW(parseWorldYaml("name: x\nresolution_m: 0.1\nbounds: {min: [0,0,0], max: [1,1,1]}\n"
                              "starts: [{position: [0.5,0.5,0.5], reach_m: -1}]\nsolids: []\n", "x"),
               WorldError);
}

// Bullet's quantized BVH addresses at most 2^21 triangles: a mesh above that (here 2^20 + 1 quads,
// the wall last, its triangles past index 2^21) must still stop the body at the wall.
TEST(Collision, MeshesBeyondTheQuantizedBvhLimitStillCollide) {
  VoxelMesh mesh;
  mesh.grid.resolution = 0.1;  // an empty grid: only the triangles collide
  const size_t filler = size_t(1) << 20;
  mesh.vertices.reserve(4 * (filler + 1));
  mesh.quads.reserve(filler + 1);
  auto quad = [&](const std::array<float, 3>& o, const std::array<float, 3>& du, const std::array<float, 3>& dv) {
    const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
    for (int c = 0; c < 4; ++c) {
      const float u = (c == 1 || c == 2) ? 1.0f : 0.0f, v = c >= 2 ? 1.0f : 0.0f;
      mesh.vertices.push_back({o[0] + u * du[0] + v * dv[0], o[1] + u * du[1] + v * dv[1], o[2] + u * du[2] + v * dv[2], 0});
    }
    mesh.quads.push_back({base, base + 1, base + 2, base + 3});
  };
  // Small squares on a floor far below, 1024 x 1024 of them.
  for (size_t i = 0; i < filler; ++i)
    quad({static_cast<float>(i % 1024) * 0.1f, static_cast<float>(i / 1024) * 0.1f, -50.0f}, {0.05f, 0, 0}, {0, 0.05f, 0});
  quad({5.0f, -2.0f, -2.0f}, {0, 4.0f, 0}, {0, 0, 4.0f});  // the wall: the plane x = 5
  const CollisionWorld c(mesh, 0.2);
  const CollisionWorld::Sweep s = c.sweep({4.0, 0.0, 0.0}, {6.0, 0.0, 0.0});
  ASSERT_TRUE(s.hit) << "the wall beyond 2^21 triangles was missed";
  EXPECT_NEAR(4.0 + 2.0 * s.fraction, 4.8, 0.02);  // the sphere (r 0.2) touches x = 5 at 4.8
}
