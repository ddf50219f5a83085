// Worlds: YAML parsing and its errors, OctoMap files, the generator, the embedded worlds.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <octomap/OcTree.h>

#include "sim/simulator.h"

using namespace uav_dqn::sim;
namespace fs = std::filesystem;

namespace {

const std::string kWorlds = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";

std::string tmpPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("uav_dqn_test_world_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const WorldError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kTiny = R"(
name: tiny
resolution_m: 0.1
bounds: {min: [0, 0, 0], max: [4, 4, 3]}
starts:
  - {position: [1, 1, 1.5], yaw_deg: 90}
materials:
  wall: {color: [200, 100, 50], texture: checker}
solids:
  - {box: {min: [3, 0, 0], max: [3.2, 4, 3]}, material: wall}
  - {cylinder: {center: [2, 3], radius: 0.3, z: [0, 2]}, material: wall}
)";

}  // namespace

TEST(World, ParsesAndBuilds) {
  const WorldSpec spec = parseWorldYaml(kTiny, "tiny.yaml");
  EXPECT_EQ(spec.name, "tiny");
  ASSERT_EQ(spec.starts.size(), 1u);
  EXPECT_NEAR(spec.starts[0].yaw_rad, M_PI / 2, 1e-12);
  ASSERT_EQ(spec.solids.size(), 2u);
  const auto tree = buildOctree(spec);
  // The wall: 2 x 40 x 30 voxels; the cylinder roughly pi r^2 / res^2 * 20 voxels.
  const auto* wall = tree->search(3.05, 2.05, 1.05);
  ASSERT_NE(wall, nullptr);
  EXPECT_TRUE(tree->isNodeOccupied(wall));
  EXPECT_EQ(tree->search(2.5, 2.05, 1.05), nullptr);  // free space is not stored
  EXPECT_NE(tree->search(2.05, 3.05, 1.05), nullptr);  // inside the cylinder
  EXPECT_EQ(tree->search(2.05, 3.05, 2.15), nullptr);  // above it
}

TEST(World, BadYamlNamesTheProblem) {
  EXPECT_NE(errorOf([] { parseWorldYaml("bounds: [1, 2", "broken.yaml"); }).find("broken.yaml: line"), std::string::npos);
  EXPECT_NE(errorOf([] { parseWorldYaml("name: x\nsolids: []\n", "nob.yaml"); }).find("missing 'bounds'"),
            std::string::npos);
  const std::string unknown = std::string(kTiny).replace(std::string(kTiny).find("material: wall}"), 15,
                                                         "material: glass}");
  EXPECT_NE(errorOf([&] { parseWorldYaml(unknown, "m.yaml"); }).find("unknown material 'glass'"), std::string::npos);
  const std::string badbox = std::string(kTiny).replace(std::string(kTiny).find("max: [3.2, 4, 3]"), 16,
                                                        "max: [2.0, 4, 3]");
  EXPECT_NE(errorOf([&] { parseWorldYaml(badbox, "b.yaml"); }).find("box max must be greater"), std::string::npos);
  const std::string outside = std::string(kTiny).replace(std::string(kTiny).find("[1, 1, 1.5]"), 11, "[9, 1, 1.5]");
  EXPECT_NE(errorOf([&] { parseWorldYaml(outside, "o.yaml"); }).find("outside the bounds"), std::string::npos);
  const std::string nan = std::string(kTiny).replace(std::string(kTiny).find("resolution_m: 0.1"), 17,
                                                     "resolution_m: .nan");
  EXPECT_NE(errorOf([&] { parseWorldYaml(nan, "n.yaml"); }).find("resolution_m"), std::string::npos);
}

TEST(World, MissingAndCorruptFiles) {
  EXPECT_NE(errorOf([] { loadWorld("/nonexistent/world.yaml", kWorlds); }).find("cannot open"), std::string::npos);
  EXPECT_NE(errorOf([] { loadWorld("/nonexistent/map.bt", kWorlds); }).find("does not exist"), std::string::npos);
  EXPECT_NE(errorOf([] { loadWorld("no_such_world", kWorlds); }).find("not an embedded world"), std::string::npos);
  const std::string bt = tmpPath("corrupt.bt"), ot = tmpPath("corrupt.ot");
  write(bt, "# Octomap OcTree binary file\nid OcTree\nsize 1000\nres 0.1\ndata\n\x01\x02garbage");
  write(ot, "# Octomap OcTree file\nid ColorOcTree\nsize 99\nres 0.1\ndata\nxx");
  EXPECT_NE(errorOf([&] { loadWorld(bt, kWorlds); }).find("corrupt"), std::string::npos);
  EXPECT_NE(errorOf([&] { loadWorld(ot, kWorlds); }).find("corrupt"), std::string::npos);
  write(bt, "");
  EXPECT_NE(errorOf([&] { loadWorld(bt, kWorlds); }).find(bt), std::string::npos);
}

TEST(World, OctomapFilesRoundTrip) {
  const World w = buildWorld(parseWorldYaml(kTiny, "tiny.yaml"));
  const std::string ot = tmpPath("tiny.ot");
  saveOctree(*w.tree, ot);
  EXPECT_FALSE(fs::exists(ot + ".tmp"));
  const World back = loadWorld(ot, kWorlds);
  EXPECT_EQ(back.tree->getNumLeafNodes(), w.tree->getNumLeafNodes());
  const auto* a = w.tree->search(3.05, 2.05, 1.05);
  const auto* b = back.tree->search(3.05, 2.05, 1.05);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->getColor(), b->getColor());

  // A plain OcTree (.bt, no colours) gets a deterministic colouring that shows geometry.
  octomap::OcTree plain(0.1);
  for (double z = 0.05; z < 2.0; z += 0.1)
    for (double y = 0.05; y < 3.0; y += 0.1)
      for (float x : {2.05f, 5.05f}) plain.updateNode(octomap::point3d(x, y, z), true);
  const std::string bt = tmpPath("plain.bt");
  ASSERT_TRUE(plain.writeBinary(bt));
  const World c1 = loadWorld(bt, kWorlds), c2 = loadWorld(bt, kWorlds);
  const auto* lo = c1.tree->search(2.05, 1.05, 0.05);
  const auto* hi = c1.tree->search(2.05, 1.05, 1.95);
  ASSERT_TRUE(lo && hi);
  EXPECT_NE(lo->getColor(), hi->getColor());  // colour varies with height
  EXPECT_EQ(lo->getColor(), c2.tree->search(2.05, 1.05, 0.05)->getColor());
  EXPECT_TRUE(c1.bounds.contains(Eigen::Vector3d(3.5, 1.5, 1.0)));
  // This map holds no observed free space: with unknown space occupied (the default) nothing is
  // free, which the simulator says; read with unknown space free, it finds free start poses.
  EXPECT_NE(errorOf([&] { Simulator(c1, SimConfig{}); }).find("unknown_space:=free"), std::string::npos);
  Simulator sim(loadOctomapFile(bt, 0.5, UnknownSpace::kFree), SimConfig{});
  EXPECT_GE(sim.starts().size(), 1u);
  for (const auto& s : sim.starts()) EXPECT_FALSE(sim.collision().blocked(s.position));
}

TEST(World, GeneratorIsSeeded) {
  const std::string a = worldToYaml(generateWorld(GeneratorConfig{}, 1));
  const std::string b = worldToYaml(generateWorld(GeneratorConfig{}, 1));
  const std::string c = worldToYaml(generateWorld(GeneratorConfig{}, 2));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // Its YAML parses back to the same world, and it simulates (starts are free).
  const WorldSpec spec = parseWorldYaml(a, "generated");
  EXPECT_EQ(worldToYaml(spec), a);
  Simulator sim(buildWorld(spec), SimConfig{});
  EXPECT_EQ(sim.starts().size(), 6u);
  const World r1 = loadWorld("random:5", kWorlds), r2 = loadWorld("random:5", kWorlds);
  EXPECT_EQ(r1.tree->getNumLeafNodes(), r2.tree->getNumLeafNodes());
  for (const char* bad : {"random:x", "random:-1", "random:", "random:99999999999999999999", "random:7x"})
    EXPECT_NE(errorOf([bad] { loadWorld(bad, kWorlds); }).find("random:<seed>, a non-negative integer"),
              std::string::npos)
        << bad;
}

// Every start sees at least start_min_view_m ahead: a world start facing a wall is refused with a
// message naming it; "yaw_deg: auto" turns a start to its most open heading; generated worlds'
// starts are all open; jittered drawn starts are drawn again until they see far enough.
TEST(World, StartsThatWouldCrashAtOnceAreRefused) {
  const std::string facing_wall = R"(
name: closet
resolution_m: 0.1
bounds: {min: [-6, -3, -1], max: [3, 3, 3]}
starts: [{position: [0, 0, 1], yaw_deg: YAW}]
materials: {m: {color: [120, 120, 120]}}
solids:
  - {box: {min: [1.0, -3, -1], max: [1.2, 3, 3]}, material: m}
  - {box: {min: [-6, -3, -1], max: [3, 3, -0.9]}, material: m}
)";
  auto world = [&](const std::string& yaw) {
    std::string text = facing_wall;
    text.replace(text.find("YAW"), 3, yaw);
    return buildWorld(parseWorldYaml(text, "closet"));
  };
  const std::string error = errorOf([&] { Simulator(world("0"), SimConfig{}); });
  EXPECT_NE(error.find("start 0 at (0.00, 0.00, 1.00), yaw 0.0 deg, sees only"), std::string::npos) << error;
  Simulator turned(world("auto"), SimConfig{});  // the wall is ahead at +x: auto turns away from it
  EXPECT_GT(std::abs(turned.starts()[0].yaw_rad), M_PI / 2);
  EXPECT_GE(turned.viewFrom(turned.starts()[0]).view_m, 2.0);
  Simulator facing(world("180"), SimConfig{});
  EXPECT_GE(facing.viewFrom(facing.starts()[0]).view_m, 2.0);
  EXPECT_EQ(worldToYaml(parseWorldYaml(worldToYaml(*world("auto").spec), "again")), worldToYaml(*world("auto").spec));

  for (const std::string name : {"long_corridor", "compact_living_room", "random:7", "random:11"}) {
    SimConfig cfg;
    cfg.camera.width = 320, cfg.camera.height = 180;
    cfg.start_jitter_m = 0.5, cfg.start_jitter_yaw_deg = 20.0;
    Simulator sim(loadWorld(name, kWorlds), cfg);  // throws if a start sees less than 2 m
    for (uint64_t draw = 1; draw <= 20; ++draw) EXPECT_GE(sim.viewFrom(sim.drawStart(draw)).view_m, 2.0) << name;
  }
}

TEST(World, EmbeddedWorlds) {
  const WorldSpec corridor = loadWorldYaml(kWorlds + "/long_corridor.yaml");
  // The paper's start (994, 95, 220) cm, yaw 21 deg, in Unreal's left-handed frame -> REP 103.
  EXPECT_NEAR(corridor.starts[0].position.x(), 9.94, 1e-9);
  EXPECT_NEAR(corridor.starts[0].position.y(), -0.95, 1e-9);
  EXPECT_NEAR(corridor.starts[0].position.z(), 2.2, 1e-9);
  EXPECT_NEAR(corridor.starts[0].yaw_rad, -21.0 * M_PI / 180.0, 1e-9);
  SimConfig cfg;
  Simulator sim(buildWorld(corridor), cfg);
  // The centre line from the start to the far end is free for the body and longer than 60 m, with
  // two turns: check it point by point.
  const std::vector<Eigen::Vector3d> path{{9.94, -0.95, 1.4}, {38.7, -0.95, 1.4}, {38.7, 20.7, 1.4}, {69.0, 20.7, 1.4}};
  double length = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double seg = (path[i] - path[i - 1]).norm();
    length += seg;
    for (double s = 0; s <= seg; s += 0.1) {
      const Eigen::Vector3d p = path[i - 1] + (path[i] - path[i - 1]) * (s / seg);
      EXPECT_EQ(sim.world().tree->search(p.x(), p.y(), p.z()), nullptr) << "centre line blocked at " << p.transpose();
    }
  }
  EXPECT_GT(length, 60.0);
  const Simulator room(loadWorld("compact_living_room", kWorlds), cfg);
  EXPECT_GE(room.starts().size(), 4u);
  EXPECT_GT(room.world().tree->getNumLeafNodes(), 20000u);
}

// A scan has holes and unknown space. By default unknown space is occupied: starts are sampled in
// observed free space only, and rays through a hole in a wall hit the unknown space behind it
// instead of returning NaN (scored as the best depth). UnknownSpace::kFree keeps the old reading.
TEST(World, ScanUnknownSpaceIsOccupiedByDefault) {
  octomap::ColorOcTree scan(0.1);
  auto at = [&](double x, double y, double z) { return scan.coordToKey(x, y, z); };
  const double L = 4.0, H = 2.5;
  for (double x = 0.05; x < L; x += 0.1)
    for (double y = 0.05; y < L; y += 0.1)
      for (double z = 0.05; z < H; z += 0.1) {
        const bool shell = x < 0.1 || y < 0.1 || z < 0.1 || x > L - 0.1 || y > L - 0.1 || z > H - 0.1;
        const bool hole = x > L - 0.1 && y > 1.5 && y < 2.5 && z > 0.8 && z < 1.8;  // a window never scanned
        const bool unscanned = x > 1 && x < 2 && y > 1 && y < 2 && z < 1.1;       // furniture never seen
        if (hole || (unscanned && !shell)) continue;                                 // unknown
        scan.updateNode(at(x, y, z), shell);
      }
  scan.updateInnerOccupancy();
  const std::string path = (std::filesystem::temp_directory_path() / "uav_dqn_scan_test.ot").string();
  saveOctree(scan, path);

  SimConfig cfg;
  cfg.camera.width = 160, cfg.camera.height = 90;
  cfg.start_min_view_m = 0.5;  // a small room
  Simulator occupied(loadOctomapFile(path), cfg);
  ASSERT_FALSE(occupied.starts().empty());
  for (const StartPose& s : occupied.starts()) {
    const Eigen::Vector3d p = s.position;
    EXPECT_TRUE(p.x() > 0.1 && p.x() < L - 0.1 && p.y() > 0.1 && p.y() < L - 0.1 && p.z() > 0.1 && p.z() < H - 0.1)
        << "a start outside the building: " << p.transpose();
    EXPECT_FALSE(p.x() > 0.8 && p.x() < 2.2 && p.y() > 0.8 && p.y() < 2.2 && p.z() < 1.3)
        << "a start inside unscanned furniture: " << p.transpose();
    EXPECT_LT(occupied.viewFrom(s).no_hit_fraction, 0.01) << "rays that hit nothing from " << p.transpose();
  }
  const StartPose facing_the_window{Eigen::Vector3d(3.0, 2.0, 1.3), 0.0, 0.0};
  EXPECT_LT(occupied.viewFrom(facing_the_window).no_hit_fraction, 0.01);
  Simulator free(loadOctomapFile(path, 0.5, UnknownSpace::kFree), cfg);
  EXPECT_GT(free.viewFrom(facing_the_window).no_hit_fraction, 0.1) << "the window should let rays out";
  std::filesystem::remove(path);
}
