#include "sim/voxel_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uav_dqn::sim {
namespace {
constexpr double kSeam = 1e-3;  // in voxels

// Ambient occlusion of the face of voxel `vox` towards `sign` along `axis`: how many voxels close in
// the free cell in front of it, in that cell's plane (edges weigh twice corners; the ring two cells
// out softens the edge). 255: open; about 0.4 of it in an inside corner.
uint8_t occlusionOf(const VoxelGrid& g, const std::array<int, 3>& vox, int axis, int sign) {
  const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
  std::array<int, 3> c = vox;
  c[axis] += sign;
  auto occ = [&](int du, int dv) {
    std::array<int, 3> q = c;
    q[ua] += du, q[va] += dv;
    return g.occupied(q[0], q[1], q[2]) ? 1.0 : 0.0;
  };
  const double edges = occ(1, 0) + occ(-1, 0) + occ(0, 1) + occ(0, -1);
  const double corners = occ(1, 1) + occ(1, -1) + occ(-1, 1) + occ(-1, -1);
  const double ring = occ(2, 0) + occ(-2, 0) + occ(0, 2) + occ(0, -2);
  const double open = 1.0 - 0.08 * edges - 0.04 * corners - 0.04 * ring;
  return static_cast<uint8_t>(std::lround(255.0 * std::clamp(open, 0.0, 1.0)));
}
}  // namespace

bool VoxelGrid::occupiedAt(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d g = (p - origin) / resolution;
  return occupied(static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())),
                  static_cast<int>(std::floor(g.z())));
}

octomap::OcTreeKey VoxelGrid::key(const std::array<int, 3>& v) const {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(origin_key[0] + v[0]),
                            static_cast<octomap::key_type>(origin_key[1] + v[1]),
                            static_cast<octomap::key_type>(origin_key[2] + v[2]));
}

VoxelMesh VoxelMesh::build(const octomap::ColorOcTree& tree, size_t max_grid_voxels,
                           const std::vector<FreeLeaf>* known_free) {
  VoxelMesh mesh;
  VoxelGrid& g = mesh.grid;
  g.resolution = tree.getResolution();
  const unsigned depth = tree.getTreeDepth();

  // Key range of the occupied leaves (a pruned leaf covers a cube of keys).
  std::array<int, 3> lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), std::numeric_limits<int>::max()};
  std::array<int, 3> hi{-1, -1, -1};
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int span = 1 << (depth - it.getDepth());
    const octomap::OcTreeKey k = it.getIndexKey();
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], static_cast<int>(k[a]));
      hi[a] = std::max(hi[a], static_cast<int>(k[a]) + span - 1);
    }
  }
  if (hi[0] < 0) throw WorldError("voxel mesh: the OctoMap has no occupied voxels");
  size_t total = 1;
  for (int a = 0; a < 3; ++a) {
    lo[a] -= 1;  // one free voxel of margin, so that every boundary face is found
    g.dims[a] = hi[a] - lo[a] + 2;
    total *= static_cast<size_t>(g.dims[a]);
    g.origin_key[a] = static_cast<octomap::key_type>(lo[a]);
  }
  if (total > max_grid_voxels)
    throw WorldError("voxel mesh: the occupied extent is " + std::to_string(g.dims[0]) + " x " +
                     std::to_string(g.dims[1]) + " x " + std::to_string(g.dims[2]) +
                     " voxels, more than the dense grid allows; use a coarser resolution");
  const octomap::point3d c0 = tree.keyToCoord(g.origin_key);
  g.origin = Eigen::Vector3d(c0.x(), c0.y(), c0.z()) - Eigen::Vector3d::Constant(g.resolution / 2);

  g.occupancy.assign(total, known_free ? 1 : 0);
  if (known_free) {
    // Unknown space is solid: only the observed free cubes (clipped to the grid) are free.
    for (const FreeLeaf& f : *known_free) {
      int a0[3], a1[3];
      for (int a = 0; a < 3; ++a) {
        a0[a] = std::max(0, static_cast<int>(f.key[a]) - lo[a]);
        a1[a] = std::min(g.dims[a], static_cast<int>(f.key[a]) - lo[a] + f.span);
      }
      for (int z = a0[2]; z < a1[2]; ++z)
        for (int y = a0[1]; y < a1[1]; ++y)
          if (a1[0] > a0[0])
            std::fill_n(g.occupancy.begin() + (static_cast<size_t>(z) * g.dims[1] + y) * g.dims[0] + a0[0],
                        a1[0] - a0[0], 0);
    }
  }
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int span = 1 << (depth - it.getDepth());
    const octomap::OcTreeKey k = it.getIndexKey();
    for (int z = 0; z < span; ++z)
      for (int y = 0; y < span; ++y) {
        const size_t row = (static_cast<size_t>(k[2] - lo[2] + z) * g.dims[1] + (k[1] - lo[1] + y)) * g.dims[0];
        std::fill_n(g.occupancy.begin() + row + (k[0] - lo[0]), span, 1);
      }
  }

  // Exposed faces, greedily merged into rectangles, plane by plane.
  std::vector<uint8_t> mask;
  for (int axis = 0; axis < 3; ++axis) {
    const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
    const int nu = g.dims[ua], nv = g.dims[va];
    mask.resize(static_cast<size_t>(nu) * nv);
    for (int sign : {-1, 1}) {
      for (int s = 0; s < g.dims[axis]; ++s) {
        bool any = false;
        std::array<int, 3> p{}, q{};
        for (int v = 0; v < nv; ++v)
          for (int u = 0; u < nu; ++u) {
            p[axis] = s, p[ua] = u, p[va] = v;
            q = p;
            q[axis] += sign;
            const bool exposed = g.occupied(p[0], p[1], p[2]) && !g.occupied(q[0], q[1], q[2]);
            mask[static_cast<size_t>(v) * nu + u] = exposed;
            any |= exposed;
          }
        if (!any) continue;
        for (int v = 0; v < nv; ++v)
          for (int u = 0; u < nu; ++u) {
            if (!mask[static_cast<size_t>(v) * nu + u]) continue;
            int w = 1;
            while (u + w < nu && mask[static_cast<size_t>(v) * nu + u + w]) ++w;
            int h = 1;
            for (; v + h < nv; ++h) {
              bool row = true;
              for (int i = 0; i < w && row; ++i) row = mask[static_cast<size_t>(v + h) * nu + u + i];
              if (!row) break;
            }
            FaceRect r{static_cast<uint8_t>(axis), static_cast<int8_t>(sign), s, u, v, w, h,
                       static_cast<uint32_t>(mesh.colors.size())};
            for (int j = 0; j < h; ++j)
              for (int i = 0; i < w; ++i) {
                mask[static_cast<size_t>(v + j) * nu + u + i] = 0;
                std::array<int, 3> vox{};
                vox[axis] = s, vox[ua] = u + i, vox[va] = v + j;
                const octomap::ColorOcTreeNode* node = tree.search(g.key(vox));
                // A voxel without a node is unknown space made solid: a neutral grey.
                const octomap::ColorOcTreeNode::Color c = node ? node->getColor() : octomap::ColorOcTreeNode::Color(96, 96, 104);
                mesh.colors.push_back({c.r, c.g, c.b});
                mesh.occlusion.push_back(occlusionOf(g, vox, axis, sign));
                mesh.brightness.push_back(mesh.occlusion.back() / 255.0f);
              }
            // Corners in the face plane, grown by kSeam so that neighbouring rectangles overlap and
            // no ray slips through a shared edge (cheaper than Embree's robust mode).
            const double plane = g.origin[axis] + (s + (sign > 0 ? 1 : 0)) * g.resolution;
            const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
            const double cu[4] = {u - kSeam, u + w + kSeam, u + w + kSeam, u - kSeam};
            const double cv[4] = {v - kSeam, v - kSeam, v + h + kSeam, v + h + kSeam};
            for (int c = 0; c < 4; ++c) {
              std::array<float, 4> vert{0, 0, 0, 0};
              vert[axis] = static_cast<float>(plane);
              vert[ua] = static_cast<float>(g.origin[ua] + cu[c] * g.resolution);
              vert[va] = static_cast<float>(g.origin[va] + cv[c] * g.resolution);
              mesh.vertices.push_back(vert);
            }
            mesh.quads.push_back({base, base + 1, base + 2, base + 3});
            mesh.rects.push_back(r);
          }
      }
    }
  }
  return mesh;
}

void VoxelMesh::assignMaterials(const WorldSpec& spec) {
  materials.clear();
  std::vector<uint16_t> index_of_solid;
  for (const Solid& s : spec.solids) {
    size_t m = 0;
    while (m < spec.materials.size() && spec.materials[m].first != s.material) ++m;
    if (m == spec.materials.size()) throw WorldError("world '" + spec.name + "': unknown material '" + s.material + "'");
    index_of_solid.push_back(static_cast<uint16_t>(m));
  }
  for (const auto& [name, mat] : spec.materials) materials.push_back(mat);
  if (materials.size() >= kNoMaterial) throw WorldError("world '" + spec.name + "': too many materials");
  material.assign(colors.size(), kNoMaterial);
  for (const FaceRect& r : rects) {
    const int ua = (r.axis + 1) % 3, va = (r.axis + 2) % 3;
    for (int j = 0; j < r.h; ++j)
      for (int i = 0; i < r.w; ++i) {
        std::array<int, 3> vox{};
        vox[r.axis] = r.slice, vox[ua] = r.u0 + i, vox[va] = r.v0 + j;
        const Eigen::Vector3d p = voxelCenter(vox);
        uint16_t m = kNoMaterial;
        for (size_t s = 0; s < spec.solids.size(); ++s)
          if (solidContains(spec.solids[s], p)) m = index_of_solid[s];
        const size_t cell = r.color_offset + static_cast<size_t>(j) * r.w + i;
        material[cell] = m;
        brightness[cell] = occlusion[cell] / 255.0f *
                           (m != kNoMaterial ? static_cast<float>(materialJitter(materials[m], grid.key(vox))) : 1.0f);
      }
  }
}

std::array<int, 3> VoxelMesh::voxelAt(uint32_t rect, const float* p) const {
  const FaceRect& r = rects[rect];
  const int ua = (r.axis + 1) % 3, va = (r.axis + 2) % 3;
  const double inv = 1.0 / grid.resolution;
  const int u = std::clamp(static_cast<int>(std::floor((p[ua] - grid.origin[ua]) * inv)), r.u0, r.u0 + r.w - 1);
  const int v = std::clamp(static_cast<int>(std::floor((p[va] - grid.origin[va]) * inv)), r.v0, r.v0 + r.h - 1);
  std::array<int, 3> vox{};
  vox[r.axis] = r.slice, vox[ua] = u, vox[va] = v;
  return vox;
}

const Rgb& VoxelMesh::colorAt(uint32_t rect, const std::array<int, 3>& voxel) const {
  const FaceRect& r = rects[rect];
  const int ua = (r.axis + 1) % 3, va = (r.axis + 2) % 3;
  return colors[r.color_offset + static_cast<size_t>(voxel[va] - r.v0) * r.w + (voxel[ua] - r.u0)];
}

Eigen::Vector3d VoxelMesh::voxelCenter(const std::array<int, 3>& v) const {
  return grid.origin + (Eigen::Vector3d(v[0], v[1], v[2]) + Eigen::Vector3d::Constant(0.5)) * grid.resolution;
}

std::vector<std::array<int, 3>> VoxelMesh::surfaceVoxels() const {
  std::vector<std::array<int, 3>> out;
  const auto& d = grid.dims;
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x)
        if (grid.occupied(x, y, z) &&
            (!grid.occupied(x - 1, y, z) || !grid.occupied(x + 1, y, z) || !grid.occupied(x, y - 1, z) ||
             !grid.occupied(x, y + 1, z) || !grid.occupied(x, y, z - 1) || !grid.occupied(x, y, z + 1)))
          out.push_back({x, y, z});
  return out;
}

}  // namespace uav_dqn::sim
