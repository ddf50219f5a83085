#include "actor/reference_policy.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uav_dqn::actor {

namespace {

// Position of values[i] when the values are sorted from the largest down.
int rankFromLargest(const std::vector<double>& values, size_t i) {
  int r = 0;
  for (size_t k = 0; k < values.size(); ++k) r += values[k] > values[i] || (values[k] == values[i] && k < i);
  return r;
}

}  // namespace

int reactiveAction(const float* depth, int width, int height, size_t step_bytes, const std::vector<double>& climb_deg,
                   const std::vector<double>& yaw_deg, float max_depth_m) {
  const int rows = static_cast<int>(climb_deg.size()), cols = static_cast<int>(yaw_deg.size());
  if (rows == 0 || cols == 0 || width < cols || height < rows)
    throw std::invalid_argument("reactive policy: a " + std::to_string(width) + "x" + std::to_string(height) +
                                " depth image cannot be split into " + std::to_string(cols) + "x" +
                                std::to_string(rows) + " cells");
  int best = -1;
  double best_depth = -1, best_turn = 0;
  for (int c = 0; c < rows; ++c)
    for (int y = 0; y < cols; ++y) {
      const int row = rankFromLargest(climb_deg, c), col = rankFromLargest(yaw_deg, y);
      const int u0 = col * width / cols, u1 = (col + 1) * width / cols;
      const int v0 = row * height / rows, v1 = (row + 1) * height / rows;
      double sum = 0;
      for (int v = v0; v < v1; ++v) {
        const float* line = reinterpret_cast<const float*>(reinterpret_cast<const char*>(depth) + v * step_bytes);
        for (int u = u0; u < u1; ++u) sum += std::isfinite(line[u]) ? std::min(line[u], max_depth_m) : max_depth_m;
      }
      const double mean = sum / ((u1 - u0) * (v1 - v0));
      const double turn = std::abs(climb_deg[c]) + std::abs(yaw_deg[y]);
      if (mean > best_depth + 1e-6 || (std::abs(mean - best_depth) <= 1e-6 && turn < best_turn))
        best = c * cols + y, best_depth = mean, best_turn = turn;
    }
  return best;
}

namespace {

float depthAt(const float* depth, size_t step_bytes, int u, int v, float max_depth_m) {
  const float d = reinterpret_cast<const float*>(reinterpret_cast<const char*>(depth) + v * step_bytes)[u];
  return std::isfinite(d) ? std::min(d, max_depth_m) : max_depth_m;  // no return: far
}

// The 10th percentile of the values (clearance that ignores a stray pixel but not a thin pole).
float lowPercentile(std::vector<float>& values) {
  const size_t k = values.size() / 10;
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

struct Gap {
  double centre_rad = 0, width_rad = -1;
};

// The widest gap of free entries (clearance >= safe_m) of `clearance`, whose entry i looks at
// angle angle_of(i); each gap narrowed by the clearance margin's angle at its own clearance.
template <typename AngleOf>
Gap widestGap(const std::vector<float>& clearance, AngleOf angle_of, const GapConfig& c) {
  Gap best;
  const int n = static_cast<int>(clearance.size());
  for (int i = 0; i < n;) {
    if (clearance[i] < c.safe_m) {
      ++i;
      continue;
    }
    int j = i;
    float least = clearance[i];
    while (j + 1 < n && clearance[j + 1] >= c.safe_m) least = std::min(least, clearance[++j]);
    const double a0 = angle_of(i), a1 = angle_of(j);  // the gap's edges
    const double shrink = std::atan2(c.body_radius_m + c.margin_m, least);
    const double lo = std::min(a0, a1) + shrink, hi = std::max(a0, a1) - shrink;
    const Gap g{(lo + hi) / 2, hi - lo};
    if (g.width_rad >= 0 && (g.width_rad > best.width_rad + 1e-9 ||
                             (std::abs(g.width_rad - best.width_rad) <= 1e-9 && std::abs(g.centre_rad) < std::abs(best.centre_rad))))
      best = g;
    i = j + 1;
  }
  return best;
}

// The index of the option nearest to `deg`.
int nearest(const std::vector<double>& options, double deg) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(options.size()); ++i)
    if (std::abs(options[i] - deg) < std::abs(options[best] - deg)) best = i;
  return best;
}

}  // namespace

int gapAction(const float* depth, int width, int height, size_t step_bytes, const std::vector<double>& climb_deg,
              const std::vector<double>& yaw_deg, const GapConfig& c) {
  if (climb_deg.empty() || yaw_deg.empty() || width < 4 || height < 4)
    throw std::invalid_argument("gap policy: needs a depth image of at least 4x4 pixels (got " + std::to_string(width) +
                                "x" + std::to_string(height) + ") and a non-empty action grid");
  const double f = (width / 2.0) / std::tan(c.hfov_rad / 2);  // focal length, pixels
  const double cx = (width - 1) / 2.0, cy = (height - 1) / 2.0;
  auto bearing = [&](int u) { return std::atan2(cx - u, f); };     // left positive
  auto elevation = [&](int v) { return std::atan2(cy - v, f); };   // up positive
  std::vector<float> band, columns(width), rows(height);
  for (int u = 0; u < width; ++u) {  // columns over the central half of the rows
    band.clear();
    for (int v = height / 4; v < height - height / 4; ++v) band.push_back(depthAt(depth, step_bytes, u, v, c.max_depth_m));
    columns[u] = lowPercentile(band);
  }
  for (int v = 0; v < height; ++v) {  // rows over the central half of the columns
    band.clear();
    for (int u = width / 4; u < width - width / 4; ++u) band.push_back(depthAt(depth, step_bytes, u, v, c.max_depth_m));
    rows[v] = lowPercentile(band);
  }
  const double deg = 180.0 / M_PI;
  int yaw = 0;
  const Gap across = widestGap(columns, bearing, c);
  if (across.width_rad >= 0) {
    yaw = nearest(yaw_deg, across.centre_rad * deg);
  } else {  // no gap: the largest turn towards the side with more room
    double left = 0, right = 0;
    for (int u = 0; u < width; ++u) (u < width / 2 ? left : right) += columns[u];
    const auto [lo, hi] = std::minmax_element(yaw_deg.begin(), yaw_deg.end());
    yaw = static_cast<int>((left >= right ? hi : lo) - yaw_deg.begin());
  }
  // Climb: towards the free rows' centre, slowed near the ceiling (top rows) and the floor.
  const Gap up_down = widestGap(rows, elevation, c);
  double want_deg = up_down.width_rad >= 0 ? up_down.centre_rad * deg : 0.0;
  float above = c.max_depth_m, below = c.max_depth_m;
  for (int v = 0; v < height / 8 + 1; ++v) above = std::min(above, rows[v]), below = std::min(below, rows[height - 1 - v]);
  const double room = want_deg > 0 ? above : below;
  int climb = nearest(climb_deg, want_deg);
  if (want_deg != 0 && room < c.slow_m) {
    int gentlest = nearest(climb_deg, 0.0);
    for (int i = 0; i < static_cast<int>(climb_deg.size()); ++i)
      if (climb_deg[i] * want_deg > 0 && (climb_deg[gentlest] * want_deg <= 0 || std::abs(climb_deg[i]) < std::abs(climb_deg[gentlest])))
        gentlest = i;
    climb = room < c.near_m ? nearest(climb_deg, 0.0) : gentlest;
  }
  return climb * static_cast<int>(yaw_deg.size()) + yaw;
}

}  // namespace uav_dqn::actor
