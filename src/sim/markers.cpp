#include "sim/markers.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>

namespace uav_dqn::sim {
namespace {

// Surface voxels merged into cubes of `factor` voxels a side, in their mean colour.
visualization_msgs::Marker coarseCubes(const Simulator& sim, const std::vector<std::array<int, 3>>& voxels, int factor,
                                       double max_z_m) {
  const VoxelMesh& mesh = sim.mesh();
  const octomap::ColorOcTree& tree = *sim.world().tree;
  std::map<std::array<int, 3>, std::array<double, 4>> cells;  // coarse cell: colour sums, count
  for (const auto& v : voxels) {
    if (mesh.voxelCenter(v).z() > max_z_m) continue;
    const std::array<int, 3> c{v[0] / factor, v[1] / factor, v[2] / factor};
    const octomap::ColorOcTreeNode* node = tree.search(mesh.grid.key(v));
    const auto rgb = node ? node->getColor() : octomap::ColorOcTreeNode::Color(200, 200, 200);
    auto& sum = cells[c];
    sum[0] += rgb.r, sum[1] += rgb.g, sum[2] += rgb.b, sum[3] += 1;
  }
  visualization_msgs::Marker m;
  m.type = visualization_msgs::Marker::CUBE_LIST;
  const double size = mesh.grid.resolution * factor;
  m.scale.x = m.scale.y = m.scale.z = size;
  for (const auto& [c, sum] : cells) {
    geometry_msgs::Point pt;
    pt.x = mesh.grid.origin[0] + (c[0] + 0.5) * size, pt.y = mesh.grid.origin[1] + (c[1] + 0.5) * size;
    pt.z = mesh.grid.origin[2] + (c[2] + 0.5) * size;
    m.points.push_back(pt);
    std_msgs::ColorRGBA col;
    col.r = static_cast<float>(sum[0] / sum[3] / 255.0), col.g = static_cast<float>(sum[1] / sum[3] / 255.0);
    col.b = static_cast<float>(sum[2] / sum[3] / 255.0), col.a = 1.0f;
    m.colors.push_back(col);
  }
  return m;
}

}  // namespace

size_t markerBytes(const visualization_msgs::Marker& m) {
  return m.points.size() * sizeof(double) * 3 + m.colors.size() * sizeof(float) * 4;
}

visualization_msgs::Marker worldMarker(const Simulator& sim, bool faces, double max_z_m, size_t budget_bytes,
                                       std::string* note) {
  const VoxelMesh& mesh = sim.mesh();
  visualization_msgs::Marker world;
  world.ns = "world";
  world.id = 0;
  world.action = visualization_msgs::Marker::ADD;
  world.pose.orientation.w = 1.0;
  world.scale.x = world.scale.y = world.scale.z = 1.0;
  world.color.a = 1.0;
  const double res = mesh.grid.resolution;
  if (faces) {
    // The renderer's merged face rectangles, two triangles each, in the mean colour of their
    // voxels shaded by the face's orientation (the fixed look's light): a few thousand points.
    world.type = visualization_msgs::Marker::TRIANGLE_LIST;
    const std::array<float, 6> light = Appearance{}.faceLight();
    for (const FaceRect& r : mesh.rects) {
      const int ua = (r.axis + 1) % 3, va = (r.axis + 2) % 3;
      const double plane = mesh.grid.origin[r.axis] + (r.slice + (r.sign > 0 ? 1 : 0)) * res;
      double lo[3], hi[3];
      lo[r.axis] = hi[r.axis] = plane;
      lo[ua] = mesh.grid.origin[ua] + r.u0 * res, hi[ua] = lo[ua] + r.w * res;
      lo[va] = mesh.grid.origin[va] + r.v0 * res, hi[va] = lo[va] + r.h * res;
      if (lo[2] >= max_z_m) continue;  // the ceiling, so that rviz sees inside
      hi[2] = std::min(hi[2], max_z_m);
      double sum[3] = {0, 0, 0};
      const size_t cells = static_cast<size_t>(r.w) * r.h;
      for (size_t c = 0; c < cells; ++c)
        for (int k = 0; k < 3; ++k) sum[k] += mesh.colors[r.color_offset + c][k];
      std_msgs::ColorRGBA col;
      const float shade = light[r.axis * 2 + (r.sign > 0)] / (255.0f * cells);
      col.r = std::min(1.0f, static_cast<float>(sum[0]) * shade), col.g = std::min(1.0f, static_cast<float>(sum[1]) * shade);
      col.b = std::min(1.0f, static_cast<float>(sum[2]) * shade), col.a = 1.0f;
      auto corner = [&](bool u_hi, bool v_hi) {
        double p[3];
        p[r.axis] = plane, p[ua] = u_hi ? hi[ua] : lo[ua], p[va] = v_hi ? hi[va] : lo[va];
        geometry_msgs::Point pt;
        pt.x = p[0], pt.y = p[1], pt.z = p[2];
        return pt;
      };
      for (const auto& [u, v] : {std::pair{false, false}, {true, false}, {true, true}, {false, false}, {true, true},
                                 {false, true}}) {
        world.points.push_back(corner(u, v));
        world.colors.push_back(col);
      }
    }
  } else {
    // Every surface voxel as a cube in its OctoMap colour (large: up to 2 million points).
    world.type = visualization_msgs::Marker::CUBE_LIST;
    world.scale.x = world.scale.y = world.scale.z = res;
    const auto voxels = mesh.surfaceVoxels();
    const size_t stride = std::max<size_t>(1, voxels.size() / 2'000'000 + 1);  // keep the message bounded
    const octomap::ColorOcTree& tree = *sim.world().tree;
    for (size_t i = 0; i < voxels.size(); i += stride) {
      const Eigen::Vector3d c = mesh.voxelCenter(voxels[i]);
      if (c.z() > max_z_m) continue;
      geometry_msgs::Point pt;
      pt.x = c.x(), pt.y = c.y(), pt.z = c.z();
      world.points.push_back(pt);
      std_msgs::ColorRGBA col;
      const octomap::ColorOcTreeNode* node = tree.search(mesh.grid.key(voxels[i]));
      const auto rgb = node ? node->getColor() : octomap::ColorOcTreeNode::Color(200, 200, 200);
      col.r = rgb.r / 255.f, col.g = rgb.g / 255.f, col.b = rgb.b / 255.f, col.a = 1.f;
      world.colors.push_back(col);
    }
  }

  world.ns = "world";
  if (note) note->clear();
  if (markerBytes(world) <= budget_bytes) return world;
  // Over the budget: coarser cubes until they fit.
  const size_t wanted = markerBytes(world);
  const auto voxels = mesh.surfaceVoxels();
  for (int factor = 2;; factor *= 2) {
    visualization_msgs::Marker coarse = coarseCubes(sim, voxels, factor, max_z_m);
    if (markerBytes(coarse) > budget_bytes && factor < 1024) continue;
    coarse.ns = world.ns, coarse.id = world.id, coarse.action = world.action, coarse.pose = world.pose;
    coarse.color = world.color;
    if (note) {
      char text[400];
      std::snprintf(text, sizeof text,
                    "the %s would latch %.1f MB to every rviz, over markers_max_mb (%.1f MB): drawn as %zu cubes of "
                    "%.2f m instead (%.1f MB; the simulation keeps its %.2f m voxels)",
                    faces ? "faces" : "voxels", wanted / 1e6, budget_bytes / 1e6, coarse.points.size(),
                    coarse.scale.x, markerBytes(coarse) / 1e6, mesh.grid.resolution);
      *note = text;
    }
    return coarse;
  }
}

}  // namespace uav_dqn::sim
