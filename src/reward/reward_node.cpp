// The reward node: see reward/reward_ros.h.
#include <ros/ros.h>

#include "reward/reward_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "reward");
  // The handles outlive the try block: the last handle's end shuts roscpp (and its logging) down.
  ros::NodeHandle nh, pnh("~");
  try {
    uav_dqn::RewardRos node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("reward: %s", e.what());
    return 1;
  }
  return 0;
}
