// RGB-D camera by ray casting (Embree) against the exact voxel faces of the world. The ray through
// each pixel centre gives planar depth (REP 118: metres along the optical axis, NaN beyond max
// range). RGB rays go on to the world's end (range limits only depth): the colour is the material's
// texture evaluated at the hit point (the voxel's OctoMap colour for scans), lit as a room is lit
// (see appearance.h: directional and ambient light, baked ambient occlusion; nothing depends on the
// distance or the viewing angle), optionally averaged over 2x2 rays per pixel.
#pragma once

#include <array>
#include <memory>
#include <stdexcept>

#include <Eigen/Geometry>

#include "sim/appearance.h"
#include "sim/voxel_mesh.h"

namespace uav_dqn::sim {

// Pinhole camera with square pixels; pixel centres at integer coordinates (ROS / OpenCV).
struct CameraModel {
  int width = 103;
  int height = 103;
  double hfov_rad = 80.0 * M_PI / 180.0;
  double max_range_m = 30.0;
  int supersample = 1;  // RGB rays per pixel along each axis: 1 or 2 (depth is always the centre ray)
  static constexpr int kMaxPixels = 8192;  // width_px and height_px at most (validate, and the sim node's reader)

  double fx() const { return 0.5 * width / std::tan(0.5 * hfov_rad); }
  double fy() const { return fx(); }
  double cx() const { return 0.5 * (width - 1); }
  double cy() const { return 0.5 * (height - 1); }
  void validate() const;  // throws std::invalid_argument naming the bad field
};

// Per-pixel hit details, for tests and tools.
struct PixelHit {
  bool hit = false;
  std::array<int, 3> voxel{0, 0, 0};  // grid coordinates in VoxelMesh::grid
  float range_m = 0.0f;               // Euclidean distance from the camera centre to the hit
};

class Renderer {
 public:
  explicit Renderer(std::shared_ptr<const VoxelMesh> mesh);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Not thread-safe (it caches the camera's rays): one thread at a time per Renderer.
  // T_world_optical: the optical frame (z forward, x right, y down) in the world frame.
  // depth: width*height floats, rgb: width*height*3 bytes, hits: width*height; each may be null.
  void render(const Eigen::Isometry3d& T_world_optical, const CameraModel& camera, float* depth, uint8_t* rgb,
              PixelHit* hits = nullptr) const;

  // The look of the following frames (lights, material gains, exposure, gamma). Noise and blur are
  // image effects the caller applies (Simulator::render).
  void setAppearance(const Appearance& look);
  // Textures evaluated at each ray's hit point (true, what the sim renders) or the voxel-centre
  // colours of the mesh (false: blocky at close range; render_bench measures what it costs).
  void setTextureAtHitPoint(bool on);

  const VoxelMesh& mesh() const { return *mesh_; }

 private:
  struct Impl;
  std::shared_ptr<const VoxelMesh> mesh_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uav_dqn::sim
