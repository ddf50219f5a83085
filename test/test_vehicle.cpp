// The continuous mode's vehicle (sim/vehicle.h): first-order response under an acceleration limit,
// hover on a stale or non-finite setpoint, MAVROS's two frames, a collision stops it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "sim/vehicle.h"

using namespace uav_dqn::sim;

namespace {

// A 20 x 20 m room with a wall across x = 5; starts at the origin heading +x and heading +y.
World room() {
  return buildWorld(parseWorldYaml(R"(
name: vehicle_room
resolution_m: 0.1
bounds: {min: [-10, -10, -3], max: [10, 10, 3]}
starts: [{position: [0, 0, 0], yaw_deg: 0}, {position: [0, 0, 0], yaw_deg: 90}]
materials: {m: {color: [90, 90, 90]}}
solids: [{box: {min: [5.0, -9, -2.5], max: [5.1, 9, 2.5]}, material: m}]
)", "vehicle_room"));
}

std::unique_ptr<Simulator> at(int start) {
  SimConfig cfg;
  cfg.start_min_view_m = 0.0;
  auto sim = std::make_unique<Simulator>(room(), cfg);
  sim->reset(start);
  return sim;
}

constexpr double kDt = 0.01;

// Holds the setpoint fresh (sent again every step) for `seconds`.
void fly(Vehicle& v, Simulator& sim, const Eigen::Vector4d& cmd, double seconds) {
  for (int i = 0; i < static_cast<int>(std::lround(seconds / kDt)); ++i) {
    v.setpoint(cmd, sim.simTime());
    v.step(sim, kDt);
  }
}

}  // namespace

TEST(Vehicle, FollowsTheSetpointWithinTheAccelerationLimit) {
  auto owned = at(0);
  Simulator& sim = *owned;
  Vehicle v(VehicleConfig{});  // tau 0.3 s, 2 m/s^2
  double before = 0.0, largest = 0.0;
  for (int i = 0; i < 300; ++i) {
    v.setpoint({1.0, 0, 0, 0}, sim.simTime());
    v.step(sim, kDt);
    largest = std::max(largest, v.velocity()[0] - before);
    before = v.velocity()[0];
  }
  EXPECT_LE(largest, 2.0 * kDt + 1e-12) << "faster than max_acceleration_mps2";
  EXPECT_NEAR(largest, 2.0 * kDt, 1e-9) << "a 1 m/s step is limited by the acceleration at first";
  EXPECT_NEAR(v.velocity()[0], 1.0, 1e-3);
  EXPECT_NEAR(sim.state().position.y(), 0.0, 1e-9);
  EXPECT_GT(sim.state().position.x(), 2.4);  // 3 s at up to 1 m/s, less the ramp
  EXPECT_LT(sim.state().position.x(), 3.0);
}

TEST(Vehicle, ASmallStepIsFirstOrder) {
  auto owned = at(0);
  Simulator& sim = *owned;
  VehicleConfig body;  // (in the local frame the turn would rotate the command)
  body.local_frame = false;
  Vehicle v(body);
  fly(v, sim, {0.1, 0, 0, 0.1}, 0.3);  // one time constant, the acceleration limit never reached
  const double expect = 0.1 * (1.0 - std::pow(1.0 - kDt / 0.3, 30));
  EXPECT_NEAR(v.velocity()[0], expect, 1e-9);
  EXPECT_NEAR(v.velocity()[3], expect, 1e-9) << "the yaw rate follows the same response";
  double yaw = 0.0, rate = 0.0;  // the yaw integrates the yaw rate, step by step
  for (int i = 0; i < 30; ++i) rate += (0.1 - rate) * kDt / 0.3, yaw += rate * kDt;
  EXPECT_NEAR(sim.state().yaw_rad, yaw, 1e-9);
}

TEST(Vehicle, AStaleOrNonFiniteSetpointHovers) {
  auto owned = at(0);
  Simulator& sim = *owned;
  Vehicle v(VehicleConfig{});
  fly(v, sim, {0.5, 0, 0, 0}, 2.0);
  ASSERT_NEAR(v.velocity()[0], 0.5, 1e-3);
  for (int i = 0; i < 45; ++i) v.step(sim, kDt);  // the last setpoint 0.45 s old: still followed
  EXPECT_NEAR(v.velocity()[0], 0.5, 1e-3);
  for (int i = 0; i < 200; ++i) v.step(sim, kDt);  // older than setpoint_timeout_s (0.5 s): hover
  EXPECT_LT(std::abs(v.velocity()[0]), 1e-3);
  fly(v, sim, {0.5, 0, 0, 0}, 2.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(v.setpoint({nan, 0, 0, 0}, sim.simTime()));
  for (int i = 0; i < 200; ++i) v.step(sim, kDt);
  EXPECT_LT(std::abs(v.velocity()[0]), 1e-3) << "a non-finite setpoint is a hover";
  EXPECT_TRUE(sim.state().position.allFinite());
}

TEST(Vehicle, ReadsTheSetpointInMavrosFrames) {
  VehicleConfig local, body;
  body.local_frame = false;
  {  // local (MAVROS's default): the world's axes, whatever the heading (here +y)
    auto owned = at(1);
    Simulator& sim = *owned;
    Vehicle v(local);
    fly(v, sim, {0, 0.5, 0, 0}, 2.0);
    EXPECT_NEAR(v.velocity()[0], 0.5, 1e-3) << "+y in the local frame is forward when heading +y";
    EXPECT_NEAR(v.velocity()[1], 0.0, 1e-9);
    EXPECT_NEAR(sim.state().position.x(), 0.0, 1e-6);
    EXPECT_GT(sim.state().position.y(), 0.7);
  }
  {  // the same forward command in the body frame
    auto owned = at(1);
    Simulator& sim = *owned;
    Vehicle v(body);
    fly(v, sim, {0.5, 0, 0, 0}, 2.0);
    EXPECT_NEAR(sim.state().position.x(), 0.0, 1e-6);
    EXPECT_GT(sim.state().position.y(), 0.7);
  }
  {  // local +x while heading +y: sideways, to the drone's right
    auto owned = at(1);
    Simulator& sim = *owned;
    Vehicle v(local);
    fly(v, sim, {0.5, 0, 0, 0}, 2.0);
    EXPECT_NEAR(v.velocity()[1], -0.5, 1e-3);
    EXPECT_GT(sim.state().position.x(), 0.7);
    EXPECT_NEAR(sim.state().position.y(), 0.0, 1e-6);
  }
}

TEST(Vehicle, ACollisionStopsIt) {
  auto owned = at(0);
  Simulator& sim = *owned;  // the wall 5 m ahead
  Vehicle v(VehicleConfig{});
  bool hit = false;
  for (int i = 0; i < 1500 && !hit; ++i) {
    v.setpoint({1.0, 0, 0, 0}, sim.simTime());
    v.step(sim, kDt);
    hit = sim.state().collision;
  }
  ASSERT_TRUE(hit);
  EXPECT_EQ(v.velocity(), Eigen::Vector4d::Zero());
  EXPECT_LT(sim.state().position.x(), 5.0);
  EXPECT_GT(sim.state().position.x(), 4.5);
}

TEST(Vehicle, RefusesABadConfiguration) {
  VehicleConfig c;
  c.time_constant_s = 0.0;
  EXPECT_THROW(Vehicle{c}, std::invalid_argument);
  c = VehicleConfig{};
  c.max_acceleration_mps2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Vehicle{c}, std::invalid_argument);
  c = VehicleConfig{};
  c.setpoint_timeout_s = -1.0;
  EXPECT_THROW(Vehicle{c}, std::invalid_argument);
}
