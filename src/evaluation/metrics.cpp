#include "evaluation/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uav_dqn::evaluation {

double trimmedMean(std::vector<double> v, double fraction) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(std::floor(fraction * static_cast<double>(v.size())));
  double sum = 0;
  for (size_t i = k; i < v.size() - k; ++i) sum += v[i];
  return sum / static_cast<double>(v.size() - 2 * k);
}

RunMetrics computeMetrics(const std::vector<EpisodeRecord>& e, size_t stable_from, double trim) {
  if (e.empty()) throw std::invalid_argument("no episodes");
  if (stable_from >= e.size())
    throw std::invalid_argument("the stable phase starts at episode index " + std::to_string(stable_from) +
                                ", past the last of " + std::to_string(e.size()));
  RunMetrics m;
  m.episodes = e.size();
  m.stable_from = stable_from;
  std::vector<double> r, d;
  m.r_max = -std::numeric_limits<double>::infinity();
  m.d_max = 0;
  for (size_t i = 0; i < e.size(); ++i) {
    m.r_max = std::max(m.r_max, e[i].cumulative_reward);
    m.d_max = std::max(m.d_max, e[i].distance_m);
    m.peak_memory_bytes = std::max(m.peak_memory_bytes, e[i].memory_bytes);
    if (i >= stable_from) r.push_back(e[i].cumulative_reward), d.push_back(e[i].distance_m);
  }
  m.r_ave = trimmedMean(r, trim);
  m.d_ave = trimmedMean(d, trim);
  return m;
}

size_t stablePhaseStart(const std::vector<EpisodeRecord>& e, double first_update_time_s) {
  if (first_update_time_s < 0) return 0;
  for (size_t i = 0; i < e.size(); ++i)
    if (e[i].end_time_s >= first_update_time_s) return i;
  return e.empty() ? 0 : e.size() - 1;
}

double improvementPercent(double a, double b) {
  return a == 0 ? std::numeric_limits<double>::quiet_NaN() : (b - a) / std::abs(a) * 100.0;
}

}  // namespace uav_dqn::evaluation
