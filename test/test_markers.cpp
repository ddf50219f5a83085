// world/markers within its budget: the embedded worlds as faces, and a large rough scan (a big
// generated world roughened like a laser scan, saved and loaded as an OctoMap file) drawn as
// coarser cubes instead of latching tens of megabytes to every rviz.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "sim/markers.h"
#include "sim/world_detail.h"

using namespace uav_dqn::sim;
namespace fs = std::filesystem;

namespace {

const std::string kWorlds = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";
constexpr size_t kBudget = 8'000'000;  // sim.yaml's markers_max_mb

// A building of 6 x 3 rooms at 8 cm, every occupied voxel given a neighbour outside its surface one
// time in three (seeded): a scan's rough surfaces, whose faces no longer merge into rectangles.
World roughScan(const fs::path& file) {
  GeneratorConfig g;
  g.rooms_x = 6, g.rooms_y = 3, g.resolution_m = 0.08;
  const World built = buildWorld(generateWorld(g, 3));
  octomap::ColorOcTree tree = *built.tree;
  std::vector<std::pair<octomap::OcTreeKey, octomap::ColorOcTreeNode::Color>> extra;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey k = it.getKey();
    if (detail::hash01(k[0], k[1], k[2], 5) > 0.33) continue;
    octomap::OcTreeKey n = k;
    const int axis = static_cast<int>(detail::hash01(k[0], k[1], k[2], 6) * 3);
    n[axis] = static_cast<octomap::key_type>(n[axis] + (detail::hash01(k[0], k[1], k[2], 7) < 0.5 ? 1 : -1));
    extra.emplace_back(n, it->getColor());
  }
  for (const auto& [k, c] : extra) tree.updateNode(k, true, true)->setColor(c);
  tree.updateInnerOccupancy();
  saveOctree(tree, file.string());
  return loadOctomapFile(file.string(), 0.5, UnknownSpace::kFree);
}

}  // namespace

TEST(Markers, EmbeddedWorldsAreFacesWithinTheBudget) {
  for (const std::string name : {"long_corridor", "compact_living_room"}) {
    const Simulator sim(loadWorld(name, kWorlds), SimConfig{});
    std::string note = "unset";
    const auto m = worldMarker(sim, true, 2.65, kBudget, &note);
    EXPECT_EQ(m.type, visualization_msgs::Marker::TRIANGLE_LIST) << name;
    EXPECT_EQ(m.points.size() % 6, 0u);
    EXPECT_GT(m.points.size(), 600u);
    EXPECT_LT(markerBytes(m), kBudget / 10) << name;
    EXPECT_EQ(note, "") << name;
  }
}

TEST(Markers, ALargeRoughScanIsDrawnCoarserWithinTheBudget) {
  const fs::path file = fs::temp_directory_path() / ("uav_dqn_rough_" + std::to_string(::getpid()) + ".ot");
  SimConfig cfg;
  cfg.generated_starts = 2;
  const Simulator sim(roughScan(file), cfg);
  fs::remove(file);
  const auto full = worldMarker(sim, true, 1e9, SIZE_MAX, nullptr);  // what it would latch without a budget
  ASSERT_GT(markerBytes(full), 3 * kBudget) << "the scan is not large enough to test the budget";
  std::string note;
  const auto capped = worldMarker(sim, true, 1e9, kBudget, &note);
  EXPECT_EQ(capped.type, visualization_msgs::Marker::CUBE_LIST);
  EXPECT_LE(markerBytes(capped), kBudget);
  EXPECT_GT(markerBytes(capped), kBudget / 8);  // the finest cubes that fit, not a few big ones
  EXPECT_EQ(capped.points.size(), capped.colors.size());
  EXPECT_NE(note.find("over markers_max_mb (8.0 MB): drawn as"), std::string::npos) << note;
  std::printf("rough scan of %zu face rectangles: %s\n", sim.mesh().rects.size(), note.c_str());
  // The cubes still cover the building: their extent is the scan's.
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  for (const auto& p : capped.points)
    lo[0] = std::min(lo[0], p.x), lo[1] = std::min(lo[1], p.y), hi[0] = std::max(hi[0], p.x), hi[1] = std::max(hi[1], p.y);
  EXPECT_GT(hi[0] - lo[0], 0.9 * (sim.world().bounds.sizes().x() - 1.0));
  EXPECT_GT(hi[1] - lo[1], 0.9 * (sim.world().bounds.sizes().y() - 1.0));
  const auto voxels = worldMarker(sim, false, 1e9, kBudget, &note);  // the voxels mode keeps the budget too
  EXPECT_LE(markerBytes(voxels), kBudget);
}
