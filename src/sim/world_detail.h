// Helpers shared by the world's files (world.cpp: the YAML schema; voxelize.cpp: solids into an
// OctoMap; scan.cpp: OctoMap files; generator.cpp: random worlds). Not part of the interface.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Geometry>
#include <octomap/ColorOcTree.h>

#include "sim/world.h"

namespace uav_dqn::sim::detail {

// SplitMix64 (Steele, Lea, Flood 2014), the one hash of the simulator's seeded streams: mix64 is
// its finaliser, splitmix64(x) = mix64(x + the golden gamma).
uint64_t mix64(uint64_t x);
uint64_t splitmix64(uint64_t x);
// Uniform in [0, 1) from a hash of three integers.
double hash01(int64_t a, int64_t b, int64_t c, uint64_t salt = 0);
Rgb scale(const Rgb& c, double f);
Rgb mix(const Rgb& a, const Rgb& b, double t);
Eigen::AlignedBox3d solidBox(const Solid& s);

// Deterministic RNG of the generators: the same sequence on every platform (no std distributions).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() { return splitmix64(state_++); }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0));
  }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(next() % static_cast<uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  uint64_t state_;
};

inline void addBox(WorldSpec& w, Eigen::Vector3d lo, Eigen::Vector3d hi, const std::string& material) {
  Solid s;
  s.shape = Solid::Shape::kBox;
  s.min = lo.cwiseMin(hi);
  s.max = lo.cwiseMax(hi);
  s.material = material;
  w.solids.push_back(s);
}

inline void addCylinder(WorldSpec& w, double x, double y, double r, double z0, double z1, const std::string& material) {
  Solid s;
  s.shape = Solid::Shape::kCylinder;
  s.center = {x, y};
  s.radius = r;
  s.min = {0, 0, z0};
  s.max = {0, 0, z1};
  s.material = material;
  w.solids.push_back(s);
}

// The generators' materials (wall, floor, ceiling, fabric, wood, metal), colours drawn from a palette.
void addMaterials(WorldSpec& w, Rng& rng);

}  // namespace uav_dqn::sim::detail
