// From a chosen action to a velocity setpoint, free of ROS (policy_node): the path the action
// describes in the simulator (climb angle, yaw change over one step of step_length_m), flown at
// speed_mps: the same curvature, whatever the speed. REP 103 body frame: x forward, z up, yaw rate
// about z, positive to the left.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/action_model.h"

namespace uav_dqn::deploy {

struct SetpointLimits {
  double speed_mps = 0.5;        // along the path
  double max_speed_mps = 1.0;    // the forward component at most
  double max_climb_mps = 0.5;    // |vz| at most
  double max_yaw_rate_rad = 1.0; // |yaw rate| at most (rad/s)
  void validate() const;         // throws std::invalid_argument naming the bad one
};

struct Setpoint {
  double vx = 0, vz = 0, yaw_rate = 0;  // m/s, m/s, rad/s in the body frame
};

// The same setpoint in the vehicle's local frame (ENU, REP 103: MAVROS setpoint_velocity/cmd_vel's
// default, mav_frame LOCAL_NED): the forward speed rotated by the heading yaw_rad; the climb rate
// and the yaw rate (about z, positive to the left) are the same in both frames.
struct LocalSetpoint {
  double vx = 0, vy = 0, vz = 0, yaw_rate = 0;  // m/s along the local x, y, z axes; rad/s
};
LocalSetpoint toLocal(const Setpoint& body, double yaw_rad);

// vx = v cos(climb), vz = v sin(climb), yaw rate = yaw change x v / step length, each clipped to
// its limit (the forward speed first, then vz and the yaw rate). Throws std::out_of_range for an
// action outside the grid.
Setpoint setpointFor(const sim::ActionModel& actions, int action, const SetpointLimits& limits);

// The position setpoint of an action: the next step's pose, where the action takes the drone from
// `position` (odometry frame, z up) heading `yaw_rad`: step_length_m along its climb and new heading,
// level (only the yaw changes). Throws std::out_of_range for an action outside the grid.
struct PoseTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
};
PoseTarget poseTargetFor(const sim::ActionModel& actions, int action, const Eigen::Vector3d& position, double yaw_rad);

// The heading of an orientation: its rotation about z (REP 103 yaw, positive to the left), from the
// direction its x axis points to (well defined while the body is not pointing straight up or down).
double yawOf(const Eigen::Quaterniond& orientation);

// The part of a camera's image that shows what the policy's training camera showed: the training
// camera's field of view (hfov, and its aspect: square pixels) centred on the principal point, from
// the camera's intrinsics (sensor_msgs/CameraInfo K: fx, fy, cx, cy). A wider camera is cropped to
// it; where the camera is narrower (on an axis) the whole image is kept on that axis and
// `narrower` says so: the policy then sees less than it was trained on. Throws
// std::invalid_argument for a size or intrinsics that are not a camera's.
struct ImageCrop {
  int x = 0, y = 0, width = 0, height = 0;  // pixels
  bool narrower = false;
  double hfov_rad = 0.0;  // the camera's, from width and fx
};
ImageCrop trainedView(int width, int height, double fx, double fy, double cx, double cy, double trained_hfov_rad,
                      int trained_width, int trained_height);

}  // namespace uav_dqn::deploy
