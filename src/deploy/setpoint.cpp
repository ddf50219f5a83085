#include "deploy/setpoint.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uav_dqn::deploy {

void SetpointLimits::validate() const {
  auto positive = [](double v, const char* name, double max) {
    if (!(v > 0 && v <= max)) throw std::invalid_argument(std::string(name) + " must be in (0, " + std::to_string(max) + "], got " + std::to_string(v));
  };
  positive(speed_mps, "speed_mps", 20.0);
  positive(max_speed_mps, "max_speed_mps", 20.0);
  positive(max_climb_mps, "max_climb_mps", 10.0);
  positive(max_yaw_rate_rad, "max_yaw_rate (rad/s)", 10.0);
}

Setpoint setpointFor(const sim::ActionModel& actions, int action, const SetpointLimits& limits) {
  const sim::ActionModel::Motion m = actions.apply(action, 0.0);  // throws out_of_range
  const double climb = std::atan2(m.displacement.z(), m.displacement.head<2>().norm());
  const double v = limits.speed_mps;
  Setpoint s;
  s.vx = std::min(v * std::cos(climb), limits.max_speed_mps);
  s.vz = std::clamp(v * std::sin(climb), -limits.max_climb_mps, limits.max_climb_mps);
  s.yaw_rate = std::clamp(m.yaw_rad * v / actions.step_m, -limits.max_yaw_rate_rad, limits.max_yaw_rate_rad);
  return s;
}

LocalSetpoint toLocal(const Setpoint& body, double yaw_rad) {
  return {body.vx * std::cos(yaw_rad), body.vx * std::sin(yaw_rad), body.vz, body.yaw_rate};
}

PoseTarget poseTargetFor(const sim::ActionModel& actions, int action, const Eigen::Vector3d& position, double yaw_rad) {
  const sim::ActionModel::Motion m = actions.apply(action, yaw_rad);  // throws out_of_range
  return {position + m.displacement, m.yaw_rad};
}

double yawOf(const Eigen::Quaterniond& orientation) {
  const Eigen::Vector3d x = orientation.normalized() * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

ImageCrop trainedView(int width, int height, double fx, double fy, double cx, double cy, double trained_hfov_rad,
                      int trained_width, int trained_height) {
  if (width <= 0 || height <= 0 || !(fx > 0) || !(fy > 0) || !std::isfinite(fx + fy + cx + cy))
    throw std::invalid_argument("camera intrinsics: a positive size and focal lengths, a finite principal point");
  if (!(trained_hfov_rad > 0 && trained_hfov_rad < M_PI) || trained_width <= 0 || trained_height <= 0)
    throw std::invalid_argument("the training camera: a field of view in (0, 180) deg and a positive size");
  ImageCrop c;
  c.hfov_rad = 2.0 * std::atan(0.5 * width / fx);
  const double half_w = fx * std::tan(0.5 * trained_hfov_rad);  // the trained view's half width, pixels
  const double half_h = fy * std::tan(0.5 * trained_hfov_rad) * trained_height / trained_width;
  // One axis: the trained view's extent around the principal point, kept inside the image.
  auto axis = [&c](double centre, double half, int size, int& start, int& extent) {
    extent = static_cast<int>(std::lround(2.0 * half));
    if (extent >= size - 1) {  // as wide as the image (within a pixel) or wider: all of it
      c.narrower = c.narrower || extent > size + 1;
      start = 0, extent = size;
      return;
    }
    extent = std::max(1, extent);
    start = std::clamp(static_cast<int>(std::lround(centre + 0.5 - half)), 0, size - extent);
  };
  axis(cx, half_w, width, c.x, c.width);
  axis(cy, half_h, height, c.y, c.height);
  return c;
}

}  // namespace uav_dqn::deploy
