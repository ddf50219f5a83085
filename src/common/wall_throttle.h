// Throttled log messages on wall time. ROS_*_THROTTLE counts ros::Time, which is sim time here and
// stands still during exactly the stalls those messages report (a lock-step sim that gets no
// action), so they would be silenced or never repeat. These count wall seconds, per call site.
#pragma once

#include <ros/console.h>
#include <ros/time.h>

#define UAV_DQN_WALL_THROTTLE(level, period, ...)                        \
  do {                                                                   \
    static double uav_dqn_last_s_ = -1e300;                              \
    const double uav_dqn_now_s_ = ros::WallTime::now().toSec();          \
    if (uav_dqn_now_s_ - uav_dqn_last_s_ >= (period)) {                  \
      uav_dqn_last_s_ = uav_dqn_now_s_;                                  \
      ROS_##level(__VA_ARGS__);                                          \
    }                                                                    \
  } while (0)

#define ROS_INFO_WALL_THROTTLE(period, ...) UAV_DQN_WALL_THROTTLE(INFO, period, __VA_ARGS__)
#define ROS_WARN_WALL_THROTTLE(period, ...) UAV_DQN_WALL_THROTTLE(WARN, period, __VA_ARGS__)
#define ROS_ERROR_WALL_THROTTLE(period, ...) UAV_DQN_WALL_THROTTLE(ERROR, period, __VA_ARGS__)
