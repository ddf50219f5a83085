// PEDRA's discrete action model: a grid of (climb, yaw) angles relative to the current heading,
// each action turning the drone by its yaw and moving it step_m along the new heading, climbing at
// its climb angle. The drone's body stays level (quadrotor hover attitude); only its yaw changes.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace uav_dqn::sim {

struct ActionModel {
  // Elevation of the motion above the horizontal, degrees, positive up (the paper's "pitch" grid;
  // named climb so that it cannot be misread as REP 103 pitch, which is positive nose-down).
  std::vector<double> climb_deg{-12.0, -6.0, 0.0, 6.0, 12.0};
  // Heading change, degrees, positive counter-clockwise seen from above (REP 103 yaw, to the left).
  std::vector<double> yaw_deg{-21.3, -10.7, 0.0, 10.7, 21.3};
  double step_m = 0.4;

  int size() const { return static_cast<int>(climb_deg.size() * yaw_deg.size()); }
  // index = climb_index * yaw_deg.size() + yaw_index.
  int climbIndex(int index) const { return index / static_cast<int>(yaw_deg.size()); }
  int yawIndex(int index) const { return index % static_cast<int>(yaw_deg.size()); }

  struct Motion {
    Eigen::Vector3d displacement;  // world frame, metres
    double yaw_rad;                // heading after the action
  };
  // Throws std::out_of_range naming the index when it is not in [0, size()).
  Motion apply(int index, double yaw_rad) const;
  std::string describe(int index) const;  // e.g. "climb +6.0 deg, yaw -10.7 deg"
  void validate() const;                  // throws std::invalid_argument
};

}  // namespace uav_dqn::sim
