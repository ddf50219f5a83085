// The simulator node: see sim/sim_ros.h and DESIGN.md's topic contract.
#include <ros/ros.h>

#include "sim/sim_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim");
  try {
    uav_dqn::SimRos node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("sim: %s", e.what());
    return 1;
  }
  return 0;
}
