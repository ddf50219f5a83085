#include "sim/vehicle.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace uav_dqn::sim {

void VehicleConfig::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0)) throw std::invalid_argument(std::string("vehicle: ") + name + " must be > 0, got " + std::to_string(v));
  };
  positive(time_constant_s, "velocity_time_constant_s");
  positive(max_acceleration_mps2, "max_acceleration_mps2");
  positive(setpoint_timeout_s, "setpoint_timeout_s");
}

Vehicle::Vehicle(const VehicleConfig& config) : config_(config) { config_.validate(); }

bool Vehicle::setpoint(const Eigen::Vector4d& cmd, double now_s) {
  const bool finite = cmd.allFinite();
  cmd_ = finite ? cmd : Eigen::Vector4d::Zero();
  cmd_time_s_ = now_s;
  have_cmd_ = true;
  return finite;
}

void Vehicle::step(Simulator& sim, double dt_s) {
  const double yaw = sim.state().yaw_rad;
  const bool fresh = have_cmd_ && sim.simTime() - cmd_time_s_ <= config_.setpoint_timeout_s;
  Eigen::Vector4d target = fresh ? cmd_ : Eigen::Vector4d::Zero();
  if (config_.local_frame)  // the local-frame command in the body frame at the current heading
    target.head<3>() = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(target.head<3>());
  Eigen::Vector4d change = (target - velocity_) * std::min(1.0, dt_s / config_.time_constant_s);
  const double limit = config_.max_acceleration_mps2 * dt_s;
  if (change.head<3>().norm() > limit) change.head<3>() *= limit / change.head<3>().norm();
  velocity_ += change;
  const Eigen::Vector3d world_v = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * velocity_.head<3>();
  sim.move(world_v * dt_s, yaw + velocity_[3] * dt_s, dt_s);
  if (sim.state().collision) velocity_.setZero();
}

}  // namespace uav_dqn::sim
