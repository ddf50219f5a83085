#include "sim/action_model.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace uav_dqn::sim {

ActionModel::Motion ActionModel::apply(int index, double yaw_rad) const {
  if (index < 0 || index >= size())
    throw std::out_of_range("action index " + std::to_string(index) + " is out of range [0, " +
                            std::to_string(size()) + ")");
  const double climb = climb_deg[climbIndex(index)] * M_PI / 180.0;
  const double yaw = std::remainder(yaw_rad + yaw_deg[yawIndex(index)] * M_PI / 180.0, 2.0 * M_PI);
  Motion m;
  m.yaw_rad = yaw;
  m.displacement = step_m * Eigen::Vector3d(std::cos(climb) * std::cos(yaw), std::cos(climb) * std::sin(yaw),
                                            std::sin(climb));
  return m;
}

std::string ActionModel::describe(int index) const {
  if (index < 0 || index >= size()) return "invalid action " + std::to_string(index);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "climb %+.1f deg, yaw %+.1f deg", climb_deg[climbIndex(index)],
                yaw_deg[yawIndex(index)]);
  return buf;
}

void ActionModel::validate() const {
  if (climb_deg.empty() || yaw_deg.empty())
    throw std::invalid_argument("actions: climb_angles_deg and yaw_angles_deg must not be empty");
  if (size() > 65534) throw std::invalid_argument("actions: more than 65534 actions");
  for (double c : climb_deg)
    if (!(std::abs(c) < 90.0)) throw std::invalid_argument("actions: climb angles must be in (-90, 90) degrees");
  for (double y : yaw_deg)
    if (!(std::abs(y) <= 180.0)) throw std::invalid_argument("actions: yaw angles must be in [-180, 180] degrees");
  if (!(step_m > 0.0 && step_m <= 10.0)) throw std::invalid_argument("actions: step_length_m must be in (0, 10]");
}

}  // namespace uav_dqn::sim
