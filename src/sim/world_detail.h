// Helpers shared by the world's files (world.cpp: the YAML schema; voxelize.cpp: solids into an
// OctoMap; scan.cpp: OctoMap files; generator.cpp: random worlds). Not part of the interface.
#pragma once

#include <cstdint>

#include <Eigen/Geometry>
#include <octomap/ColorOcTree.h>

#include "sim/world.h"

namespace uav_dqn::sim::detail {

uint64_t splitmix64(uint64_t x);
// Uniform in [0, 1) from a hash of three integers.
double hash01(int64_t a, int64_t b, int64_t c, uint64_t salt = 0);
Rgb scale(const Rgb& c, double f);
Rgb mix(const Rgb& a, const Rgb& b, double t);
Eigen::AlignedBox3d solidBox(const Solid& s);

}  // namespace uav_dqn::sim::detail
