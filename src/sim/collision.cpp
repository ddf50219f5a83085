#include "sim/collision.h"

#include <stdexcept>
#include <string>

#include <btBulletCollisionCommon.h>

namespace uav_dqn::sim {

struct CollisionWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  btTriangleMesh triangles{true, false};  // 32-bit indices, 3-component vertices
  std::unique_ptr<btBvhTriangleMeshShape> shape;
  btCollisionObject object;
  btSphereShape sphere{1.0};
  btCollisionObject probe;

  explicit Impl(double r) : sphere(static_cast<btScalar>(r)) {}
};

CollisionWorld::CollisionWorld(const VoxelMesh& mesh, double body_radius_m)
    : grid_(mesh.grid), radius_(body_radius_m) {
  if (!(body_radius_m > 0.0 && body_radius_m < 10.0))
    throw std::invalid_argument("collision: body_radius_m must be in (0, 10), got " + std::to_string(body_radius_m));
  impl_ = std::make_unique<Impl>(body_radius_m);
  auto vert = [&](uint32_t i) {
    const auto& v = mesh.vertices[i];
    return btVector3(v[0], v[1], v[2]);
  };
  for (const auto& q : mesh.quads) {
    impl_->triangles.addTriangle(vert(q[0]), vert(q[1]), vert(q[2]), false);
    impl_->triangles.addTriangle(vert(q[0]), vert(q[2]), vert(q[3]), false);
  }
  if (mesh.quads.empty()) return;
  // Bullet's quantized BVH addresses at most 2^21 triangles (above that it misses collisions in
  // Release builds): larger worlds get the unquantized tree.
  const bool quantized = mesh.quads.size() * 2 < (size_t(1) << 21);
  impl_->shape = std::make_unique<btBvhTriangleMeshShape>(&impl_->triangles, quantized);
  impl_->object.setCollisionShape(impl_->shape.get());
  impl_->world.addCollisionObject(&impl_->object);
  impl_->probe.setCollisionShape(&impl_->sphere);
  impl_->world.updateAabbs();
}

CollisionWorld::~CollisionWorld() = default;

CollisionWorld::Sweep CollisionWorld::sweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  Sweep out;
  if (!impl_->shape) return out;
  const btVector3 a(from.x(), from.y(), from.z()), b(to.x(), to.y(), to.z());
  if ((b - a).length2() < 1e-12) {
    out.hit = blocked(from);
    out.fraction = out.hit ? 0.0 : 1.0;
    return out;
  }
  btTransform ta, tb;
  ta.setIdentity();
  tb.setIdentity();
  ta.setOrigin(a);
  tb.setOrigin(b);
  btCollisionWorld::ClosestConvexResultCallback cb(a, b);
  impl_->world.convexSweepTest(&impl_->sphere, ta, tb, cb, 0.0f);
  if (cb.hasHit()) {
    out.hit = true;
    out.fraction = cb.m_closestHitFraction;
  }
  // A motion that ends inside a solid (possible only when starting inside one) is a hit too.
  if (!out.hit && grid_.occupiedAt(to)) out = Sweep{true, 0.0};
  return out;
}

bool CollisionWorld::blocked(const Eigen::Vector3d& p) const {
  if (grid_.occupiedAt(p)) return true;
  if (!impl_->shape) return false;
  struct Contact : btCollisionWorld::ContactResultCallback {
    bool any = false;
    btScalar addSingleResult(btManifoldPoint& pt, const btCollisionObjectWrapper*, int, int,
                             const btCollisionObjectWrapper*, int, int) override {
      if (pt.getDistance() <= 0) any = true;
      return 0;
    }
  } contact;
  btTransform t;
  t.setIdentity();
  t.setOrigin(btVector3(p.x(), p.y(), p.z()));
  impl_->probe.setWorldTransform(t);
  impl_->world.contactTest(&impl_->probe, contact);
  return contact.any;
}

}  // namespace uav_dqn::sim
