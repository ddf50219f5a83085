// rostest: the closed loop toward a real drone. The corridor-only policy (results/corridor_policy)
// flies through deploy.launch (policy_node) against the sim's continuous mode in the long
// corridor: nothing moves before it is enabled; enabled, it makes progress without a collision
// for 20 s of sim time; disabled, the setpoints are zero and the drone comes to a hover. (A
// stopped camera: deploy.test.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>

#include "uav_dqn/ResetEpisode.h"
#include "uav_dqn/StepInfo.h"
#include "wait_for.h"

TEST(ClosedLoop, TheCorridorPolicyFliesTheCorridorFromALiveCamera) {
  ros::NodeHandle nh;
  uav_dqn::StepInfo last;
  bool collided = false;
  ros::Subscriber info = nh.subscribe<uav_dqn::StepInfo>("/uav0/step_info", 100, [&](const auto& m) {
    last = *m;
    collided |= m->collision;
  });
  geometry_msgs::TwistStamped cmd;
  ros::Time cmd_at;
  ros::Subscriber cmd_sub = nh.subscribe<geometry_msgs::TwistStamped>("/uav0/cmd_vel", 100, [&](const auto& m) {
    cmd = *m;
    cmd_at = ros::Time::now();
  });
  ros::ServiceClient enable = nh.serviceClient<std_srvs::SetBool>("/policy_node/set_enabled");
  ASSERT_TRUE(enable.waitForExistence(ros::Duration(60.0)));
  ASSERT_TRUE(waitSpinning([&] { return last.step > 5 && !cmd.header.stamp.isZero(); }, 60.0));

  // Disabled: 3 s of sim time without moving.
  const double before = last.distance_m;
  const ros::Time t0 = ros::Time::now();
  ASSERT_TRUE(waitSpinning([&] { return (ros::Time::now() - t0).toSec() > 3.0; }, 60.0));
  EXPECT_NEAR(last.distance_m, before, 1e-6) << "the drone moved before the policy was enabled";

  std_srvs::SetBool on;
  on.request.data = true;
  ASSERT_TRUE(enable.call(on));
  const ros::Time t1 = ros::Time::now();
  ASSERT_TRUE(waitSpinning([&] { return (ros::Time::now() - t1).toSec() > 20.0 || collided; }, 120.0));
  EXPECT_FALSE(collided) << "a collision after " << last.distance_m << " m";
  EXPECT_GT(last.distance_m - before, 8.0) << "20 s at 1 m/s should make progress along the corridor";
  std::printf("closed loop: %.2f m in %.1f s of sim time without a collision\n", last.distance_m - before,
              (ros::Time::now() - t1).toSec());

  std_srvs::SetBool off;
  off.request.data = false;
  ASSERT_TRUE(enable.call(off));
  const ros::Time t2 = ros::Time::now();
  ASSERT_TRUE(waitSpinning([&] { return (ros::Time::now() - t2).toSec() > 2.0; }, 60.0));
  EXPECT_EQ(cmd.twist.linear.x, 0.0);
  const double stopped = last.distance_m;
  const ros::Time t3 = ros::Time::now();
  ASSERT_TRUE(waitSpinning([&] { return (ros::Time::now() - t3).toSec() > 2.0; }, 60.0));
  EXPECT_LT(last.distance_m - stopped, 0.05) << "the drone kept moving after it was disabled";
}

// MAVROS's default wiring flies along the drone's heading. From the start of draw 1 (heading 97
// degrees, along the corridor's +y leg) the drone must move where it looks: its body-frame
// velocity (odometry's twist) forward, not sideways. A node that sends body-frame twists into the
// local-frame reading flies along the map's x axis instead: sideways and backwards at that heading.
TEST(ClosedLoop, SetpointsFlyAlongTheHeadingWiredAsMavrosDefaults) {
  ros::NodeHandle nh;
  double forward = 0, sideways = 0;
  int samples = 0;
  bool flying = false;
  ros::Subscriber odom = nh.subscribe<nav_msgs::Odometry>("/uav0/odom", 100, [&](const auto& m) {
    if (!flying) return;
    forward += m->twist.twist.linear.x, sideways += std::abs(m->twist.twist.linear.y), ++samples;
  });
  ros::ServiceClient reset = nh.serviceClient<uav_dqn::ResetEpisode>("/uav0/reset");
  ros::ServiceClient enable = nh.serviceClient<std_srvs::SetBool>("/policy_node/set_enabled");
  ASSERT_TRUE(reset.waitForExistence(ros::Duration(60.0)));
  ASSERT_TRUE(enable.waitForExistence(ros::Duration(60.0)));
  uav_dqn::ResetEpisode r;
  r.request.start_index = uav_dqn::ResetEpisode::Request::DRAWN_START;
  r.request.draw = 1;
  ASSERT_TRUE(reset.call(r) && r.response.success) << r.response.message;
  const double yaw = 2.0 * std::atan2(r.response.pose.orientation.z, r.response.pose.orientation.w);
  ASSERT_GT(std::abs(std::remainder(yaw, M_PI)), 0.8) << "the test needs a start heading far from the map's x axis";
  std_srvs::SetBool on;
  on.request.data = true;
  ASSERT_TRUE(enable.call(on));
  const ros::Time t0 = ros::Time::now();
  ASSERT_TRUE(waitSpinning([&] { return (ros::Time::now() - t0).toSec() > 1.0; }, 60.0));  // speeding up
  flying = true;
  const ros::Time t1 = ros::Time::now();
  ASSERT_TRUE(waitSpinning([&] { return (ros::Time::now() - t1).toSec() > 3.0; }, 60.0));
  flying = false;
  std_srvs::SetBool off;
  off.request.data = false;
  ASSERT_TRUE(enable.call(off));
  ASSERT_GT(samples, 20);
  forward /= samples, sideways /= samples;
  std::printf("closed loop, heading %.0f deg: %.2f m/s forward, %.2f m/s sideways (body frame)\n", yaw * 180 / M_PI,
              forward, sideways);
  EXPECT_GT(forward, 0.5) << "the drone does not fly where it looks";
  EXPECT_LT(sideways, 0.25 * forward) << "the drone flies sideways: a body-frame twist read in the local frame?";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_closed_loop");
  return RUN_ALL_TESTS();
}
