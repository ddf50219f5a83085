// The world's surface as exact voxel faces, built once from the OctoMap: a dense occupancy grid of
// the occupied extent, and every face between an occupied and a non-occupied voxel, merged greedily
// into rectangles per plane. Each rectangle keeps the colour of every voxel behind it, so a hit on
// it gives the exact voxel (and its OctoMap colour) without a tree lookup. Renderer and collision
// both use this one structure, so the camera and the body see the same geometry as the OctoMap.
// Per face cell it also bakes ambient occlusion (how much of the free space in front of the face is
// closed in by neighbouring voxels) and, for worlds described by solids, the material behind it, so
// that the renderer can evaluate the material's texture at the exact hit point.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <octomap/ColorOcTree.h>

#include "sim/world.h"

namespace uav_dqn::sim {

// Dense occupancy over the occupied voxels' key range plus one free voxel on each side.
struct VoxelGrid {
  double resolution = 0.1;
  octomap::OcTreeKey origin_key;              // key of grid voxel (0, 0, 0)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // minimum corner of grid voxel (0, 0, 0), metres
  std::array<int, 3> dims{0, 0, 0};
  std::vector<uint8_t> occupancy;             // x fastest

  bool occupied(int x, int y, int z) const {
    if (x < 0 || y < 0 || z < 0 || x >= dims[0] || y >= dims[1] || z >= dims[2]) return false;
    return occupancy[(static_cast<size_t>(z) * dims[1] + y) * dims[0] + x] != 0;
  }
  bool occupiedAt(const Eigen::Vector3d& p) const;  // the voxel containing p
  octomap::OcTreeKey key(const std::array<int, 3>& voxel) const;
};

// One merged rectangle of faces: all faces of voxels (slice along `axis`, u0..u0+w-1 along axis
// u = (axis+1)%3, v0..v0+h-1 along axis v = (axis+2)%3) whose side facing `sign` is exposed.
struct FaceRect {
  uint8_t axis;
  int8_t sign;   // +1: the face on the voxel's +axis side, -1: on its -axis side
  int slice;
  int u0, v0, w, h;
  uint32_t color_offset;  // its w*h cells in VoxelMesh::colors (and occlusion, material), row-major over v then u
};

struct VoxelMesh {
  VoxelGrid grid;
  std::vector<FaceRect> rects;
  std::vector<Rgb> colors;
  std::vector<uint8_t> occlusion;  // per cell: 255 open, lower where neighbouring voxels close the face in
  static constexpr uint16_t kNoMaterial = 0xFFFF;
  std::vector<Material> materials;  // of the world's description; empty for scans
  std::vector<uint16_t> material;   // per cell: index into materials, or kNoMaterial
  std::vector<float> brightness;    // per cell: occlusion / 255, times the material's voxel jitter
  std::vector<std::array<float, 4>> vertices;      // 4 per rect (x, y, z, padding)
  std::vector<std::array<uint32_t, 4>> quads;      // vertex indices of each rect

  // Throws WorldError when the occupied extent is too large for a dense grid.
  // known_free: when given, only these cubes are free inside the grid (a scan whose unknown space
  // is occupied); otherwise every voxel that is not an occupied leaf is free.
  static VoxelMesh build(const octomap::ColorOcTree& tree, size_t max_grid_voxels = size_t(1) << 30,
                         const std::vector<FreeLeaf>* known_free = nullptr);
  // The material behind every cell, from the solids that voxelised the tree (the last solid that
  // holds the voxel's centre, as buildOctree paints them).
  void assignMaterials(const WorldSpec& spec);

  // The voxel behind the point p (on or near rect r's plane).
  std::array<int, 3> voxelAt(uint32_t rect, const float* p) const;
  const Rgb& colorAt(uint32_t rect, const std::array<int, 3>& voxel) const;
  Eigen::Vector3d voxelCenter(const std::array<int, 3>& voxel) const;
  std::vector<std::array<int, 3>> surfaceVoxels() const;  // occupied voxels with an exposed face
};

}  // namespace uav_dqn::sim
