// The paper's depth reward (Eqs. 9-13), free of ROS: clip the depth at thresh and normalise, take the
// central window, sort, drop the fraction lambda at each end, average the rest into D_new. The
// reward is CRASH_REWARD and the episode ends when D_new < crash_threshold, otherwise D_new.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace uav_dqn::reward {

struct RewardConfig {
  double thresh_m = 20.0;         // depth clip, metres (NaN and +inf count as thresh)
  // Central window as a fraction of the image's width and height, so that every camera means the
  // same window (PEDRA: the central half of 320x180, 160x90 px).
  double window_width_fraction = 0.5;
  double window_height_fraction = 0.5;
  double trim_fraction = 0.1;     // lambda: fraction dropped at each end of the sorted window
  double crash_threshold = 0.07;  // on the normalised D_new
  double crash_reward = -1.0;

  // Returns an empty string when valid, else what is wrong (naming the parameter).
  std::string validate() const;
};

struct RewardResult {
  double depth_score = 0.0;  // D_new in [0, 1]
  double reward = 0.0;       // depth_score, or crash_reward
  bool crash = false;
};

class DepthReward {
 public:
  explicit DepthReward(RewardConfig config);  // throws std::invalid_argument when invalid

  // depth: row-major metres, `stride` floats per row. Throws std::invalid_argument for an empty image.
  RewardResult compute(const float* depth, int width, int height, int stride) const;
  // The window in pixels for an image of this size: round(fraction * size), at least 1.
  std::pair<int, int> windowSize(int width, int height) const;

  const RewardConfig& config() const { return config_; }

 private:
  RewardConfig config_;
  mutable std::vector<float> window_;  // scratch
};

}  // namespace uav_dqn::reward
