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

}  // namespace uav_dqn::deploy
