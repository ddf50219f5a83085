// rostest: the closed loop toward a real drone. The corridor-only policy (results/corridor_policy)
// flies through deploy.launch (policy_node) against the sim's continuous mode in the long
// corridor: nothing moves before it is enabled; enabled, it makes progress without a collision
// for 20 s of sim time; disabled, the setpoints are zero and the drone comes to a hover. (A
// stopped camera: deploy.test.)
#include <gtest/gtest.h>

#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>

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

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_closed_loop");
  return RUN_ALL_TESTS();
}
