// Solids into an OctoMap: the voxeliser, and the materials' colours (textures and jitter).
#include <algorithm>
#include <cmath>
#include <string>

#include "sim/world.h"
#include "sim/world_detail.h"

namespace uav_dqn::sim {
namespace detail {

uint64_t mix64(uint64_t x) {
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

uint64_t splitmix64(uint64_t x) { return mix64(x + 0x9E3779B97F4A7C15ull); }

double hash01(int64_t a, int64_t b, int64_t c, uint64_t salt) {
  uint64_t h = splitmix64(static_cast<uint64_t>(a) ^ splitmix64(static_cast<uint64_t>(b) ^
                                                                splitmix64(static_cast<uint64_t>(c) ^ salt)));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

Rgb scale(const Rgb& c, double f) {
  Rgb out;
  for (int i = 0; i < 3; ++i) out[i] = static_cast<uint8_t>(std::clamp(c[i] * f, 0.0, 255.0));
  return out;
}

Rgb mix(const Rgb& a, const Rgb& b, double t) {
  Rgb out;
  for (int i = 0; i < 3; ++i) out[i] = static_cast<uint8_t>(std::clamp(a[i] * (1 - t) + b[i] * t, 0.0, 255.0));
  return out;
}

Eigen::AlignedBox3d solidBox(const Solid& s) {
  if (s.shape == Solid::Shape::kBox) return {s.min, s.max};
  return {Eigen::Vector3d(s.center.x() - s.radius, s.center.y() - s.radius, s.min.z()),
          Eigen::Vector3d(s.center.x() + s.radius, s.center.y() + s.radius, s.max.z())};
}

}  // namespace detail

namespace {

using detail::hash01;
using detail::mix;
using detail::scale;

// The material's pattern at point p (no per-voxel jitter).
Rgb textureAt(const Material& m, const Eigen::Vector3d& p) {
  const double s = std::max(m.texture_scale_m, 1e-3);
  Rgb c = m.color;
  switch (m.texture) {
    case Texture::kPlain: break;
    case Texture::kChecker: {
      const int64_t parity = static_cast<int64_t>(std::floor(p.x() / s) + std::floor(p.y() / s) + std::floor(p.z() / s));
      if (parity & 1) c = m.color2;
      break;
    }
    case Texture::kStripes:
      if (static_cast<int64_t>(std::floor((p.x() + p.y()) / s)) & 1) c = m.color2;
      break;
    case Texture::kBricks: {
      const double row_h = s / 2;
      const int64_t row = static_cast<int64_t>(std::floor(p.z() / row_h));
      const double along = p.x() + p.y() + (row & 1 ? s / 2 : 0.0);
      const double fa = along / s - std::floor(along / s);
      const double fz = p.z() / row_h - std::floor(p.z() / row_h);
      if (fa < 0.18 || fz < 0.25) c = m.color2;  // mortar
      break;
    }
    case Texture::kNoise: {
      const double t = hash01(static_cast<int64_t>(std::floor(p.x() / s)), static_cast<int64_t>(std::floor(p.y() / s)),
                              static_cast<int64_t>(std::floor(p.z() / s)), 77);
      c = mix(m.color, m.color2, t);
      break;
    }
  }
  return c;
}

double jitterOf(const Material& m, const octomap::OcTreeKey& k) {
  return 1.0 + m.noise * (2.0 * hash01(k[0], k[1], k[2], 13) - 1.0);
}

bool insideSolid(const Solid& s, const Eigen::Vector3d& p) {
  if (p.z() < s.min.z() || p.z() > s.max.z()) return false;
  if (s.shape == Solid::Shape::kBox)
    return p.x() >= s.min.x() && p.x() <= s.max.x() && p.y() >= s.min.y() && p.y() <= s.max.y();
  return (p.head<2>() - s.center).squaredNorm() <= s.radius * s.radius;
}

}  // namespace

Rgb materialTexture(const Material& m, const Eigen::Vector3d& p) { return textureAt(m, p); }

double materialJitter(const Material& m, const octomap::OcTreeKey& k) { return jitterOf(m, k); }

bool solidContains(const Solid& s, const Eigen::Vector3d& p) { return insideSolid(s, p); }

std::shared_ptr<octomap::ColorOcTree> buildOctree(const WorldSpec& spec) {
  validate(spec, "world '" + spec.name + "'");
  auto tree = std::make_shared<octomap::ColorOcTree>(spec.resolution_m);
  const float occupied = tree->getClampingThresMaxLog();
  for (const auto& s : spec.solids) {
    const Material& mat = spec.material(s.material);
    const Eigen::AlignedBox3d box = detail::solidBox(s);
    const octomap::OcTreeKey lo = tree->coordToKey(box.min().x(), box.min().y(), box.min().z());
    const octomap::OcTreeKey hi = tree->coordToKey(box.max().x(), box.max().y(), box.max().z());
    size_t filled = 0;
    // int loops: a key of 65535 (the key range's edge) must not wrap the counter around.
    for (int x = lo[0]; x <= hi[0]; ++x)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int z = lo[2]; z <= hi[2]; ++z) {
          const octomap::OcTreeKey k(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                                     static_cast<octomap::key_type>(z));
          const octomap::point3d c = tree->keyToCoord(k);
          const Eigen::Vector3d p(c.x(), c.y(), c.z());
          if (!insideSolid(s, p)) continue;
          ++filled;
          octomap::ColorOcTreeNode* node = tree->updateNode(k, occupied, true);
          node->setLogOdds(occupied);
          const Rgb rgb = scale(textureAt(mat, p), jitterOf(mat, k));
          node->setColor(rgb[0], rgb[1], rgb[2]);
        }
    // A voxel is filled when its centre lies inside the solid: one thinner than a voxel may hold
    // none and would vanish from the world (camera and collision alike).
    if (filled == 0)
      throw WorldError("world '" + spec.name + "': solid " + std::to_string(&s - spec.solids.data()) + " (" +
                       (s.shape == Solid::Shape::kBox ? "box" : "cylinder") + ", material '" + s.material +
                       "') holds no voxel centre at resolution " + std::to_string(spec.resolution_m) +
                       " m: make it at least a voxel thick or the resolution finer");
  }
  tree->updateInnerOccupancy();
  return tree;
}

World buildWorld(const WorldSpec& spec) {
  World w;
  w.name = spec.name;
  w.spec = std::make_shared<const WorldSpec>(spec);
  w.tree = buildOctree(spec);
  w.bounds = spec.bounds;
  w.starts = spec.starts;
  return w;
}
}  // namespace uav_dqn::sim
