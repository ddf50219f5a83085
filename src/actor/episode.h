// The actor's bookkeeping of one episode, free of ROS: return, safe flight distance from the
// odometry, steps, wall time, and how it ended.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "learner/config.h"

namespace uav_dqn::actor {

enum class EndReason { kNone, kCrash, kCollision, kTimeout, kDistance };

struct EpisodeLimits {
  int max_steps = 1000;       // a truncation, not a terminal
  double distance_cap_m = 0;  // 0: none (validation flights end at it)
};

class EpisodeTracker {
 public:
  void start(uint32_t episode, const Eigen::Vector3d& position, double wall_time_s);
  // One observation after an action: its reward, flags and the drone's position. Returns how the
  // episode ends here (kNone: it goes on).
  EndReason observe(double reward, bool crash, bool collision, const Eigen::Vector3d& position,
                    const EpisodeLimits& limits);

  uint32_t episode() const { return episode_; }
  uint32_t steps() const { return steps_; }
  double cumulativeReward() const { return reward_; }
  double distance() const { return distance_; }
  double wallTime(double now_s) const { return now_s - t0_; }
  // Processing time per metre flown; NaN before any distance.
  double timePerMetre(double now_s) const {
    return distance_ > 0 ? wallTime(now_s) / distance_ : std::numeric_limits<double>::quiet_NaN();
  }

 private:
  uint32_t episode_ = 0, steps_ = 0;
  double reward_ = 0, distance_ = 0, t0_ = 0;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
};

// Resizes an rgb8 image (row stride `step` bytes) to size x size into out (size*size*3), by area
// averaging when shrinking. Throws std::invalid_argument when the buffer does not hold the image.
void resizeRgb(const uint8_t* data, size_t bytes, int width, int height, int step, int size, std::vector<uint8_t>& out);
// A camera image of a common encoding (rgb8, bgr8, rgba8, bgra8, mono8: sensor_msgs' names) as the
// network's input: converted to rgb8, then resizeRgb, as the actor does in training. Throws
// std::invalid_argument naming an encoding it does not take or a buffer too small for the image.
void toNetworkInput(const std::string& encoding, const uint8_t* data, size_t bytes, int width, int height, int step,
                    int size, std::vector<uint8_t>& out);

// An image in memory: `step` bytes per row, `bytes` in all.
struct ImageView {
  const uint8_t* data = nullptr;
  size_t bytes = 0;
  int width = 0, height = 0, step = 0;
};
// A 32FC1 depth image (metres) as the network's depth channel, read as the reward reads it:
// min(depth, max_m) / max_m (NaN, +inf: max_m; below 0: 0), resized to size x size by area
// averaging, in 8 bits (out: size*size). With fill_px > 0 a NaN pixel (no data) first takes the
// smallest depth of the valid pixels within fill_px pixels (NetworkConfig::depth_hole_fill_px).
// With valid_channel, out (size*size*2) interleaves per pixel the depth and the share of the camera
// pixels behind it that have data (not NaN, before any filling), in 8 bits
// (NetworkConfig::depth_valid_channel). Throws std::invalid_argument when the buffer does not hold
// the image.
void depthToNetwork(const ImageView& depth, int size, double max_m, std::vector<uint8_t>& out, int fill_px = 0,
                    bool valid_channel = false);
// The holes' filling of depthToNetwork, in place on a w x h 32FC1 image (row-major, no padding).
void fillDepthHoles(float* depth, int w, int h, int fill_px);
// The network's input (net.input): rgb, the rgb8 image by resizeRgb (3 channels); depth, the depth
// image by depthToNetwork (1, or 2 with network.depth_valid_channel); rgbd, both interleaved per
// pixel (4: r, g, b, depth). The image a network does not take may be empty. Throws
// std::invalid_argument for a missing or unusable one.
void networkInput(const learner::NetworkConfig& net, const ImageView& rgb, const ImageView& depth,
                  std::vector<uint8_t>& out);

}  // namespace uav_dqn::actor
