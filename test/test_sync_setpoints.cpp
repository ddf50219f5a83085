// rostest: the continuous sim's sync_setpoints. A "policy" here answers each camera image 0.2 s of
// wall time after it arrived: the sim's clock must not have moved meanwhile (the loop's latency is
// camera_latency_s alone, however slow the policy), the latency must still hold, and the sim must
// go on after each answer; with no answer it goes on after sync_timeout_s.
#include <gtest/gtest.h>

#include <vector>

#include <geometry_msgs/TwistStamped.h>
#include <rosgraph_msgs/Clock.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include "wait_for.h"

TEST(SyncSetpoints, TheClockWaitsForTheSetpoint) {
  ros::NodeHandle nh;
  double clock_s = -1;
  ros::Subscriber clock = nh.subscribe<rosgraph_msgs::Clock>("/clock", 100, [&](const auto& c) { clock_s = c->clock.toSec(); });
  ros::Publisher cmd = nh.advertise<geometry_msgs::TwistStamped>("/uav0/cmd_vel", 10);
  bool answer = true;
  std::vector<double> late, waited;  // per image: sim time at arrival less its stamp; sim time that passed until the answer
  std::vector<ros::WallTime> arrivals;
  std::vector<ros::WallTimer> answers;
  ros::Subscriber depth = nh.subscribe<sensor_msgs::Image>("/uav0/camera/depth/image_raw", 100, [&](const sensor_msgs::Image::ConstPtr& m) {
    if (clock_s < 0) return;
    arrivals.push_back(ros::WallTime::now());
    late.push_back(clock_s - m->header.stamp.toSec());
    if (!answer) return;
    const double at = clock_s;
    answers.push_back(nh.createWallTimer(ros::WallDuration(0.2), [&, at](const ros::WallTimerEvent&) {
      waited.push_back(clock_s - at);
      geometry_msgs::TwistStamped t;
      t.header.stamp = ros::Time(clock_s);
      t.twist.linear.x = 0.3;
      cmd.publish(t);
    }, true));
  });
  ASSERT_TRUE(waitSpinning([&] { return waited.size() >= 8; }, 60.0)) << waited.size() << " images answered";
  for (size_t i = 0; i < waited.size(); ++i) EXPECT_LE(waited[i], 0.011) << "image " << i << ": the clock ran on while the policy thought";
  for (size_t i = 0; i < late.size(); ++i) {
    EXPECT_GE(late[i], 0.1 - 0.011) << "image " << i;
    EXPECT_LE(late[i], 0.1 + 0.011) << "image " << i;
  }
  // Unanswered, the sim goes on after sync_timeout_s (0.5 s) of wall time per frame.
  answer = false;
  const size_t before = arrivals.size();
  ASSERT_TRUE(waitSpinning([&] { return arrivals.size() >= before + 4; }, 20.0)) << "no frames without answers";
  const double gap = (arrivals.back() - arrivals[arrivals.size() - 2]).toSec();
  EXPECT_GE(gap, 0.45) << "unanswered frames must wait sync_timeout_s";
  EXPECT_LE(gap, 2.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sync_setpoints");
  return RUN_ALL_TESTS();
}
