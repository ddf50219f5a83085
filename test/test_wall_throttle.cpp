// Throttled warnings count wall time: with sim time standing still (a lock-step sim that gets no
// action: exactly when these warnings matter) ROS_WARN_THROTTLE repeats never, the wall throttle
// once a period.
#include <gtest/gtest.h>

#include <ros/console.h>
#include <ros/time.h>

#include "common/wall_throttle.h"

TEST(WallThrottle, RepeatsWhileSimTimeStandsStill) {
  ros::Time::init();
  ros::Time::setNow(ros::Time(5.0));  // sim time, frozen
  int wall = 0, sim = 0;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(2.3);
  while (ros::WallTime::now() < end) {
    ROS_WARN_WALL_THROTTLE(1.0, "wall-throttled %d", ++wall);
    ROS_WARN_THROTTLE(1.0, "sim-throttled %d", ++sim);
    ros::WallDuration(0.01).sleep();
  }
  EXPECT_EQ(wall, 3);  // at 0, 1 and 2 s of wall time
  EXPECT_EQ(sim, 1);   // sim time never moved on
}
