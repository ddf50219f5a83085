// The continuous mode's vehicle, as a flight controller flies velocity setpoints (ROS-free; the sim
// node's mode continuous wires it): the body-frame velocity and yaw rate follow the newest setpoint
// with a first-order response and an acceleration limit, a setpoint older than setpoint_timeout_s
// makes it hover (zero), and a collision stops it. Setpoints are read as MAVROS's setpoint_velocity
// reads them: in the local frame (its default: linear velocity on the world's axes) or the body
// frame (mav_frame BODY_NED).
#pragma once

#include <Eigen/Core>

#include "sim/simulator.h"

namespace uav_dqn::sim {

struct VehicleConfig {
  double time_constant_s = 0.3;        // of the first-order velocity response
  double max_acceleration_mps2 = 2.0;  // of the linear velocity
  double setpoint_timeout_s = 0.5;     // an older setpoint: hover
  bool local_frame = true;             // setpoints in the local frame (else the body frame)
  void validate() const;               // throws std::invalid_argument naming the bad field
};

class Vehicle {
 public:
  explicit Vehicle(const VehicleConfig& config);  // throws std::invalid_argument
  // A setpoint (vx, vy, vz, yaw rate; m/s, rad/s) received at sim time now_s. A non-finite one is
  // taken as zero (a hover); returns false then.
  bool setpoint(const Eigen::Vector4d& cmd, double now_s);
  // One physics step of dt_s: the velocity follows the fresh setpoint (zero when stale or none),
  // and the simulator's drone moves with it (Simulator::move); a collision zeroes the velocity.
  void step(Simulator& sim, double dt_s);
  void stop() { velocity_.setZero(); }  // a new flight: at rest
  // The drone's velocity in the body frame (vx, vy, vz, yaw rate), its odometry's twist.
  const Eigen::Vector4d& velocity() const { return velocity_; }
  const VehicleConfig& config() const { return config_; }

 private:
  VehicleConfig config_;
  Eigen::Vector4d cmd_ = Eigen::Vector4d::Zero();
  Eigen::Vector4d velocity_ = Eigen::Vector4d::Zero();
  double cmd_time_s_ = 0.0;
  bool have_cmd_ = false;
};

}  // namespace uav_dqn::sim
