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
