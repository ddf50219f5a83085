#include "sim/depth_sensor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/world_detail.h"

namespace uav_dqn::sim {

namespace {

std::string bad(const std::string& field, double v, const std::string& rule) {
  return "depth_sensor/" + field + " must be " + rule + ", got " + std::to_string(v);
}

bool inUnit(double v) { return v >= 0.0 && v <= 1.0; }

}  // namespace

void DepthSensorConfig::validate() const {
  if (!(min_range_m >= 0.0 && min_range_m < 100.0)) throw std::invalid_argument(bad("min_range_m", min_range_m, "in [0, 100)"));
  if (!(max_range_m > min_range_m && max_range_m <= 65.0))
    throw std::invalid_argument(bad("max_range_m", max_range_m, "above min_range_m and at most 65 (16-bit millimetres)"));
  if (!(noise_per_m2 >= 0.0 && noise_per_m2 <= 1.0)) throw std::invalid_argument(bad("noise_per_m2", noise_per_m2, "in [0, 1]"));
  if (!(edge_jump > 0.0 && edge_jump <= 10.0)) throw std::invalid_argument(bad("edge_jump", edge_jump, "in (0, 10]"));
  if (!inUnit(edge_dropout)) throw std::invalid_argument(bad("edge_dropout", edge_dropout, "in [0, 1]"));
  if (!inUnit(surface_dropout)) throw std::invalid_argument(bad("surface_dropout", surface_dropout, "in [0, 1]"));
  if (!(surface_patch_m > 0.0 && surface_patch_m <= 100.0))
    throw std::invalid_argument(bad("surface_patch_m", surface_patch_m, "in (0, 100]"));
}

void DepthSensorRanges::validate() const {
  auto check = [](const char* key, const std::pair<double, double>& r, double hi) {
    if (!(r.first >= 0.0 && r.first <= r.second && r.second <= hi))
      throw std::invalid_argument(std::string("depth_sensor/ranges/") + key + " must be [lo, hi] with 0 <= lo <= hi <= " +
                                  std::to_string(hi) + ", got [" + std::to_string(r.first) + ", " +
                                  std::to_string(r.second) + "]");
  };
  check("noise_per_m2", noise_per_m2, 1.0);
  check("edge_dropout", edge_dropout, 1.0);
  check("surface_dropout", surface_dropout, 1.0);
}

DepthSensorConfig drawDepthSensor(const DepthSensorConfig& nominal, const DepthSensorRanges& ranges, uint64_t seed,
                                  uint64_t draw) {
  if (!ranges.enabled) return nominal;
  detail::Rng rng(detail::splitmix64(detail::splitmix64(seed ^ 0x5e4502ull) + draw));
  DepthSensorConfig c = nominal;
  c.noise_per_m2 = rng.uniform(ranges.noise_per_m2.first, ranges.noise_per_m2.second);
  c.edge_dropout = rng.uniform(ranges.edge_dropout.first, ranges.edge_dropout.second);
  c.surface_dropout = rng.uniform(ranges.surface_dropout.first, ranges.surface_dropout.second);
  return c;
}

void senseDepth(const float* depth, const PixelHit* hits, int width, int height, const DepthSensorConfig& c,
                double voxel_m, uint64_t world_salt, uint64_t frame_seed, uint16_t* out) {
  const double voxels_per_patch = std::max(1e-9, c.surface_patch_m / voxel_m);
  // Counter-based draws: pixel i's from a hash of (frame, i), so that a pixel's noise does not
  // depend on its neighbours and no-data pixels cost no draws.
  const uint64_t frame = detail::splitmix64(frame_seed ^ 0xde9750ull);
  auto unit = [](uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); };
  auto isEdge = [&](int u, int v) {
    const float d = depth[static_cast<size_t>(v) * width + u];
    auto jump = [&](int uu, int vv) {
      if (uu < 0 || vv < 0 || uu >= width || vv >= height) return false;
      const float e = depth[static_cast<size_t>(vv) * width + uu];
      if (!std::isfinite(e)) return true;  // the border of something against nothing hit
      return std::abs(e - d) > c.edge_jump * std::min(d, e);
    };
    return jump(u - 1, v) || jump(u + 1, v) || jump(u, v - 1) || jump(u, v + 1);
  };
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      const float d = depth[i];
      out[i] = 0;
      if (!std::isfinite(d) || d < c.min_range_m || d > c.max_range_m) continue;
      const uint64_t h1 = detail::splitmix64(frame + 2 * i), h2 = detail::splitmix64(frame + 2 * i + 1);
      const double edge_draw = unit(h1), u1 = std::max(unit(h2), 1e-300), u2 = unit(detail::mix64(h1 ^ h2));
      if (c.surface_dropout > 0.0 && hits && hits[i].hit) {
        const auto& g = hits[i].voxel;
        const auto cell = [&](int k) { return static_cast<int64_t>(std::floor(g[k] / voxels_per_patch)); };
        if (detail::hash01(cell(0), cell(1), cell(2), world_salt) < c.surface_dropout) continue;
      }
      if (c.edge_dropout > 0.0 && edge_draw < c.edge_dropout && isEdge(u, v)) continue;
      const double gauss = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
      const double z = d + c.noise_per_m2 * static_cast<double>(d) * d * gauss;
      const double mm = std::round(z * 1000.0);
      // Noise may carry a reading past the range; the driver still reports it (clamped to 16 bits).
      out[i] = mm < 1.0 ? 0 : static_cast<uint16_t>(std::min(mm, 65535.0));
    }
}

}  // namespace uav_dqn::sim
