#include "actor/episode.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace uav_dqn::actor {

void EpisodeTracker::start(uint32_t episode, const Eigen::Vector3d& position, double wall_time_s) {
  episode_ = episode;
  steps_ = 0;
  reward_ = 0;
  distance_ = 0;
  t0_ = wall_time_s;
  last_ = position;
}

EndReason EpisodeTracker::observe(double reward, bool crash, bool collision, const Eigen::Vector3d& position,
                                  const EpisodeLimits& limits) {
  ++steps_;
  reward_ += reward;
  distance_ += (position - last_).norm();
  last_ = position;
  if (collision) return EndReason::kCollision;
  if (crash) return EndReason::kCrash;
  if (limits.distance_cap_m > 0 && distance_ >= limits.distance_cap_m) return EndReason::kDistance;
  if (static_cast<int>(steps_) >= limits.max_steps) return EndReason::kTimeout;
  return EndReason::kNone;
}

void resizeRgb(const uint8_t* data, size_t bytes, int width, int height, int step, int size, std::vector<uint8_t>& out) {
  if (width <= 0 || height <= 0 || step < width * 3 || bytes < static_cast<size_t>(step) * height)
    throw std::invalid_argument("image buffer of " + std::to_string(bytes) + " bytes does not hold " +
                                std::to_string(width) + "x" + std::to_string(height) + " rgb8 pixels with step " +
                                std::to_string(step));
  out.resize(static_cast<size_t>(size) * size * 3);
  const cv::Mat in(height, width, CV_8UC3, const_cast<uint8_t*>(data), static_cast<size_t>(step));
  cv::Mat dst(size, size, CV_8UC3, out.data());
  if (width == size && height == size) in.copyTo(dst);
  else cv::resize(in, dst, dst.size(), 0, 0, width > size ? cv::INTER_AREA : cv::INTER_LINEAR);
}

void toNetworkInput(const std::string& encoding, const uint8_t* data, size_t bytes, int width, int height, int step,
                    int size, std::vector<uint8_t>& out) {
  int channels = 0, code = -1;
  if (encoding == "rgb8") channels = 3;
  else if (encoding == "bgr8") channels = 3, code = cv::COLOR_BGR2RGB;
  else if (encoding == "rgba8") channels = 4, code = cv::COLOR_RGBA2RGB;
  else if (encoding == "bgra8") channels = 4, code = cv::COLOR_BGRA2RGB;
  else if (encoding == "mono8") channels = 1, code = cv::COLOR_GRAY2RGB;
  else
    throw std::invalid_argument("image encoding '" + encoding + "' is not one the policy takes (rgb8, bgr8, rgba8, bgra8, mono8)");
  if (code < 0) return resizeRgb(data, bytes, width, height, step, size, out);
  if (width <= 0 || height <= 0 || step < width * channels || bytes < static_cast<size_t>(step) * height)
    throw std::invalid_argument("image buffer of " + std::to_string(bytes) + " bytes does not hold " + std::to_string(width) +
                                "x" + std::to_string(height) + " " + encoding + " pixels with step " + std::to_string(step));
  const cv::Mat in(height, width, CV_8UC(channels), const_cast<uint8_t*>(data), static_cast<size_t>(step));
  cv::Mat rgb;
  cv::cvtColor(in, rgb, code);
  resizeRgb(rgb.data, rgb.total() * 3, width, height, width * 3, size, out);
}

void fillDepthHoles(float* depth, int w, int h, int fill_px) {
  // fill_px passes of a 3 x 3 minimum over the valid neighbours, each pass filling only the pixels
  // still without data: after pass k a hole pixel holds the nearest surface within k pixels.
  std::vector<float> next(depth, depth + static_cast<size_t>(w) * h);
  for (int pass = 0; pass < fill_px; ++pass) {
    bool changed = false;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const size_t i = static_cast<size_t>(v) * w + u;
        if (!std::isnan(depth[i])) continue;
        float best = std::numeric_limits<float>::quiet_NaN();
        for (int dv = std::max(0, v - 1); dv <= std::min(h - 1, v + 1); ++dv)
          for (int du = std::max(0, u - 1); du <= std::min(w - 1, u + 1); ++du) {
            const float d = depth[static_cast<size_t>(dv) * w + du];
            if (!std::isnan(d) && !(d >= best)) best = d;
          }
        if (!std::isnan(best)) next[i] = best, changed = true;
      }
    if (!changed) break;
    std::copy(next.begin(), next.end(), depth);
  }
}

namespace {
// A w x h float image (values in [0, 1]) resized to size x size by area averaging (linear when
// growing), in 8 bits: out[i * stride + offset] for pixel i (with stride 1 written in place).
void toBytes(const cv::Mat& image, int size, std::vector<uint8_t>& out, int stride, int offset) {
  cv::Mat small;
  if (image.cols == size && image.rows == size) small = image;
  else cv::resize(image, small, cv::Size(size, size), 0, 0, image.cols > size ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::Mat bytes = stride == 1 ? cv::Mat(size, size, CV_8UC1, out.data() + offset) : cv::Mat();
  small.convertTo(bytes, CV_8UC1, 255.0);  // rounds and saturates; with stride 1 straight into out
  if (stride == 1) return;
  for (int i = 0, n = size * size; i < n; ++i) out[static_cast<size_t>(i) * stride + offset] = bytes.data[i];
}
}  // namespace

void depthToNetwork(const ImageView& depth, int size, double max_m, std::vector<uint8_t>& out, int fill_px,
                    bool valid_channel) {
  const int w = depth.width, h = depth.height;
  if (!depth.data || w <= 0 || h <= 0 || depth.step < w * 4 || depth.bytes < static_cast<size_t>(depth.step) * h)
    throw std::invalid_argument("depth buffer of " + std::to_string(depth.bytes) + " bytes does not hold " +
                                std::to_string(w) + "x" + std::to_string(h) + " 32FC1 pixels with step " +
                                std::to_string(depth.step));
  cv::Mat normalised(h, w, CV_32FC1);
  const float max = static_cast<float>(max_m);
  for (int v = 0; v < h; ++v) {
    float* row = normalised.ptr<float>(v);
    std::memcpy(row, depth.data + static_cast<size_t>(v) * depth.step, static_cast<size_t>(w) * 4);
  }
  cv::Mat valid;
  if (valid_channel) {  // before the filling: which camera pixels have data
    valid.create(h, w, CV_32FC1);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) valid.at<float>(v, u) = std::isnan(normalised.at<float>(v, u)) ? 0.0f : 1.0f;
  }
  if (fill_px > 0) fillDepthHoles(normalised.ptr<float>(), w, h, fill_px);
  for (int v = 0; v < h; ++v) {
    float* row = normalised.ptr<float>(v);
    for (int u = 0; u < w; ++u) row[u] = std::isnan(row[u]) ? 1.0f : std::clamp(row[u], 0.0f, max) / max;
  }
  const int stride = valid_channel ? 2 : 1;
  out.resize(static_cast<size_t>(size) * size * stride);
  toBytes(normalised, size, out, stride, 0);
  if (valid_channel) toBytes(valid, size, out, stride, 1);
}

void networkInput(const learner::NetworkConfig& net, const ImageView& rgb, const ImageView& depth,
                  std::vector<uint8_t>& out) {
  const int size = net.input_size;
  if (net.input == "rgb") return resizeRgb(rgb.data, rgb.bytes, rgb.width, rgb.height, rgb.step, size, out);
  if (net.input == "depth")
    return depthToNetwork(depth, size, net.depth_max_m, out, net.depth_hole_fill_px, net.depth_valid_channel);
  thread_local std::vector<uint8_t> colour, distance;
  resizeRgb(rgb.data, rgb.bytes, rgb.width, rgb.height, rgb.step, size, colour);
  depthToNetwork(depth, size, net.depth_max_m, distance, net.depth_hole_fill_px);
  out.resize(static_cast<size_t>(size) * size * 4);
  for (size_t i = 0, n = distance.size(); i < n; ++i) {
    out[4 * i] = colour[3 * i], out[4 * i + 1] = colour[3 * i + 1], out[4 * i + 2] = colour[3 * i + 2];
    out[4 * i + 3] = distance[i];
  }
}

}  // namespace uav_dqn::actor
