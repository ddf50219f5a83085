#include "reward/reward.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace uav_dqn::reward {

std::string RewardConfig::validate() const {
  if (!(thresh_m > 0.0 && std::isfinite(thresh_m))) return "thresh_m must be positive and finite";
  if (!(window_width_fraction > 0.0 && window_width_fraction <= 1.0))
    return "window_width_fraction must be in (0, 1]";
  if (!(window_height_fraction > 0.0 && window_height_fraction <= 1.0))
    return "window_height_fraction must be in (0, 1]";
  if (!(trim_fraction >= 0.0 && trim_fraction < 0.5)) return "trim_fraction (lambda) must be in [0, 0.5)";
  if (!(crash_threshold >= 0.0 && crash_threshold <= 1.0)) return "crash_threshold must be in [0, 1]";
  if (!std::isfinite(crash_reward)) return "crash_reward must be finite";
  return {};
}

DepthReward::DepthReward(RewardConfig config) : config_(config) {
  const std::string error = config_.validate();
  if (!error.empty()) throw std::invalid_argument("reward: " + error);
}

std::pair<int, int> DepthReward::windowSize(int width, int height) const {
  auto px = [](double fraction, int size) {
    return std::clamp(static_cast<int>(std::lround(fraction * size)), 1, std::max(1, size));
  };
  return {px(config_.window_width_fraction, width), px(config_.window_height_fraction, height)};
}

RewardResult DepthReward::compute(const float* depth, int width, int height, int stride) const {
  if (width < 1 || height < 1 || stride < width)
    throw std::invalid_argument("depth image " + std::to_string(width) + "x" + std::to_string(height) + " (stride " +
                                std::to_string(stride) + ") is empty or its stride is too small");
  const auto [ww, wh] = windowSize(width, height);
  const int x0 = (width - ww) / 2, y0 = (height - wh) / 2;
  const float thresh = static_cast<float>(config_.thresh_m);
  window_.resize(static_cast<size_t>(ww) * wh);
  size_t n = 0;
  for (int y = y0; y < y0 + wh; ++y) {
    const float* row = depth + static_cast<size_t>(y) * stride;
    for (int x = x0; x < x0 + ww; ++x) {
      float d = row[x];
      if (std::isnan(d) || d > thresh) d = thresh;  // NaN: nothing hit within range
      if (d < 0.0f) d = 0.0f;
      window_[n++] = d / thresh;
    }
  }
  // Drop the k smallest and k largest, average the rest.
  const size_t k = static_cast<size_t>(std::floor(config_.trim_fraction * static_cast<double>(n)));
  auto begin = window_.begin(), end = window_.begin() + n;
  if (k > 0) {
    std::nth_element(begin, begin + k, end);
    std::nth_element(begin + k, end - k, end);
  }
  double sum = 0.0;
  for (auto it = begin + k; it != end - k; ++it) sum += *it;
  RewardResult r;
  r.depth_score = sum / static_cast<double>(n - 2 * k);
  r.crash = r.depth_score < config_.crash_threshold;
  r.reward = r.crash ? config_.crash_reward : r.depth_score;
  return r;
}

}  // namespace uav_dqn::reward
