// The learner's progress line (one ROS_INFO every progress_period_s): what a user watching a
// training reads. A figure that has no value yet (no episode ended, no update in the window, the
// random phase's steps/s for the training's ETA) is printed as "-", never as nan or a guess.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace uav_dqn::learner {

struct Progress {
  int64_t iterations = 0, max_iterations = 0;  // env steps; max 0 = no limit
  uint64_t episodes = 0;                       // ended since the start of the training
  size_t recent = 0;                           // episodes in the mean below
  double last_return = 0, mean_return = 0, mean_distance_m = 0;
  double greedy_probability = 0;
  int updates_in_window = 0;  // updates since the last line, with their loss sum
  double loss_sum = 0;
  double steps_per_s = 0, updates_per_s = 0;
  int64_t target_frames = 0, target_frames_computed = 0;  // in the window
  // With demonstrations (DemonstrationConfig): the window's sums of their share of each batch and
  // of the large-margin loss.
  bool demonstrations = false;
  double demonstration_share_sum = 0, margin_loss_sum = 0;
};

std::string hms(double seconds);  // "HH:MM:SS", "--:--:--" when unknown or absurd
std::string progressLine(const Progress& p);

}  // namespace uav_dqn::learner
