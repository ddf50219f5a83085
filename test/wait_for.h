// Deadline loop for the rostests: polls `done` until it holds or `seconds` of wall time pass.
#pragma once

#include <functional>

#include <ros/ros.h>

inline bool waitFor(const std::function<bool()>& done, double seconds) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    if (done()) return true;
    ros::WallDuration(0.005).sleep();
  }
  return done();
}

// The same, processing this thread's ROS callbacks (ros::spinOnce) between polls, for tests without
// a spinner thread: their callbacks and their checks run in one thread and share state without locks.
inline bool waitSpinning(const std::function<bool()>& done, double seconds) {
  return waitFor([&] {
    ros::spinOnce();
    return done();
  }, seconds);
}
