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

}  // namespace uav_dqn::actor
