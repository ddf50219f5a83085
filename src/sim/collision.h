// The drone's body (a sphere) against the world's static geometry, with Bullet: the body is swept
// along each step's motion, so a step through a thin wall collides even when its end point is free.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "sim/voxel_mesh.h"

namespace uav_dqn::sim {

class CollisionWorld {
 public:
  // The geometry is the voxel mesh's faces (the same surfaces the camera sees).
  CollisionWorld(const VoxelMesh& mesh, double body_radius_m);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  struct Sweep {
    bool hit = false;
    double fraction = 1.0;  // share of the motion that is free, in [0, 1]
  };
  Sweep sweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;

  // The body at p touches a surface or lies inside a solid.
  bool blocked(const Eigen::Vector3d& p) const;

  double radius() const { return radius_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const VoxelGrid& grid_;
  double radius_;
};

}  // namespace uav_dqn::sim
